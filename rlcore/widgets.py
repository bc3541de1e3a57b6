"""The app's widget options that rlcore itself reads or sets, declared once.

The guided tour (:mod:`rlcore.walkthroughs`) sets the Credit, Representations and Control pages'
widgets, and ``rlcore export`` reads the Credit page's settings file; the pages draw their
widgets from these same tuples, so a label changed here changes all three.
"""

#: The tabs of the Representations, Credit and Control pages (only the open one runs).
REPR_TABS = {"curve": "MSE vs dimension", "pca": "2-D PCA of the features", "gallery": "Basis functions"}
CREDIT_TABS = {"maps": "Open world and mazes (Fig 6.1-6.2)", "chain": "Multi-chain (Fig 6.3-6.6)"}
CONTROL_TABS = {"learn": "Learn a policy (Alg. 1)", "sweep": "Steps vs d (Fig 4.8)",
                "tasks": "Several tasks, one representation (§5.4)"}
#: The Control page's §5.4 editing tools (its radio, and the links that set it).
CONTROL_TOOLS = ("goal (+100, ends the episode)", "danger (-10)", "clear")

#: The Credit page's options: its environments, step-size schedules (thesis §6.4.1, §6.4.2),
#: frame views, strides and speeds (frames per second of the play button).
CREDIT_ENVS = ("open world (Fig 6.1)", "the sidebar's environment")
CREDIT_SCHEDULES = ("1/√k per episode (thesis §6.4.1)", "constant", "n(s)^-d per visit (thesis §6.4.2)")
CREDIT_VIEWS = ("every step of a window of episodes", "one frame per episode (its end)")
CREDIT_STRIDES = ("auto", 1, 2, 5, 10, 20, 50, 100)
CREDIT_SPEEDS = (1, 2, 4, 8, 16, 32)
