"""gim-morl: GIM-MORL (Abdelfattah, Merrick, Hu) reproduced as a command-line orchestrator."""

__version__ = "0.1.0"
