"""The Streamlit layer the pages share: the sidebar, links, caches, charts and export menus.

It lives beside ``pages/`` rather than in it so that Streamlit's page discovery never lists a
helper module as a page.  rlcore never imports it; the pages and app.py do.
"""
