"""gim-morl: GIM-MORL (Abdelfattah, Merrick, Hu) reproduced as a command-line orchestrator.

``import gim.envs`` registers the env ids (``gim/TreasureSearch-v0`` ...) with Gymnasium, as ``import
mo_gymnasium`` does for its own; :func:`register` does the same by name.  ``import gim`` alone imports nothing
heavy, so the ``gim`` command's start-up stays light.
"""

__version__ = "0.1.0"


def register() -> None:
    """Register every registered scenario's Gymnasium id (idempotent)."""
    from gim.envs.ids import register_envs

    register_envs()
