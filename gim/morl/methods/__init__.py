"""The compared methods behind one interface (:class:`gim.morl.methods.base.Method`)."""

from __future__ import annotations

from gim.errors import UserError

METHODS = ("gim_morl", "im_morl", "ols", "tlo", "random_skills")


def method_class(name: str):
    """The Method subclass for a method name."""
    if name == "gim_morl":
        from gim.morl.methods.gim_morl import GIMMORL

        return GIMMORL
    if name == "im_morl":
        from gim.morl.methods.im_morl import IMMORL

        return IMMORL
    if name == "ols":
        from gim.morl.methods.ols import OLS

        return OLS
    if name == "tlo":
        from gim.morl.methods.tlo import TLO

        return TLO
    if name == "random_skills":
        from gim.morl.methods.random_skills import RandomSkills

        return RandomSkills
    raise UserError(f"unknown method '{name}'; valid choices: {', '.join(METHODS)}")
