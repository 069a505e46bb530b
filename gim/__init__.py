"""gim-morl: GIM-MORL (Abdelfattah, Merrick, Hu) reproduced as a command-line orchestrator.

``import gim`` registers the env ids (``gim/TreasureSearch-v0`` ...) with
Gymnasium, as ``import mo_gymnasium`` does for its own; when Gymnasium is not
imported yet, the ids are registered the moment it is (so ``import gim``
itself, and the ``gim`` command's start-up, stay light).
"""

import sys

__version__ = "0.1.0"


def _register_when_gymnasium_is_imported() -> None:
    from gim._ids import register_envs

    if "gymnasium" in sys.modules and hasattr(sys.modules["gymnasium"], "register"):
        register_envs()
        return
    import importlib.abc
    import importlib.machinery

    class _Hook(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name != "gymnasium":
                return None
            sys.meta_path.remove(self)
            spec = importlib.machinery.PathFinder.find_spec(name, path)
            if spec is None or spec.loader is None:
                return spec
            run = spec.loader.exec_module

            def exec_module(module):
                run(module)
                register_envs()

            spec.loader.exec_module = exec_module
            return spec

    sys.meta_path.insert(0, _Hook())


_register_when_gymnasium_is_imported()
