"""The one exception type for bad user input.

Everything a user can get wrong (a maze file, a dimension, a gamma) raises
:class:`InputError` with a message meant to be shown as it is: the CLI prints it
on one line of stderr and exits with status 2, the app shows it with ``st.error``.
"""


class InputError(ValueError):
    """Invalid user input; ``str(err)`` is a complete, user-facing sentence."""
