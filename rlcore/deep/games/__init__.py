"""The MinAtar games with randomness (Freeway, Asterix, Seaquest), one module each.

Each module transcribes one ``minatar.environments.<game>.Env`` as pure JAX functions:
``reset(key)``, ``step(state, action, u)`` and ``observe(state)``, where ``u`` holds
the game's ``N_UNIFORMS`` uniform numbers for the frame, mapped to spawns exactly as
MinAtar maps its ``RandomState.rand``/``randint`` calls (so a test can replay the
reference's own random stream).  :mod:`rlcore.deep.minatar` registers them.
"""
