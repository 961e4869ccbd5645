"""The handcrafted policies HDC and BA-HDC: deterministic expert rules on the summary state.

The rules are those of an expert HIS designer (Young et al. 2010; PyDial's HDC policy has the
same shape): answer what the user asked; with one matching object, offer it and execute once
the user has grounded it (and, while the command itself is in doubt, confirm it rather than
offer again); with several, let her choose (select between two or three, else ask
what tells them apart); with none, tell her what is there; confirm when the belief is shaky,
ask again when it is very low; say goodbye when she does. Every branch falls back on the next
admissible action, so the policy always answers and never loops on an impossible action.

BA-HDC is HDC plus one rule, tried before the object rules: when the top partition's
description picks, in the user's beliefs, an object that is not where she believes
(d-status ``divergent``, the object unique in her view, b(top) high enough), state the
divergence (inform-divergent-belief). Without a divergence the rule cannot fire, and the
fallbacks never pick it, so on classic tasks BA-HDC and HDC take the same actions
(tests/his/test_policies.py checks it on every summary state, tests/his/test_manager.py on
whole dialogues).

Both are deliberately reasonable, not weak: the non-aware HDC also informs the user where an
object she describes really is, once nothing matches her description; it only cannot know
*before* offering the robot's namesake that her description comes from a false belief.
"""

from __future__ import annotations

from his.actions import first_admissible
from his.config import DialogueConfig
from his.policy import Policy
from his.summary import SummaryState

FALLBACK = ("request", "confirm", "offer", "select", "inform", "repeat", "bye")


class HandcraftedPolicy(Policy):
    """HDC (``belief_aware=False``) or BA-HDC (``belief_aware=True``).

    Args:
        belief_aware: add the divergence rule (BA-HDC).
        config: the thresholds on b(top) (`DialogueConfig.execute_threshold`, ...); the
            default config's when None.
    """

    def __init__(self, belief_aware: bool = False, config: DialogueConfig | None = None) -> None:
        self.belief_aware = bool(belief_aware)
        self.config = config or DialogueConfig(belief_aware=self.belief_aware)
        self.name = "ba-hdc" if self.belief_aware else "hdc"

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        chosen = first_admissible(self._preferences(state), admissible)
        if chosen is None:
            chosen = first_admissible(FALLBACK, admissible)
        if chosen is None:  # only unusual actions are offered; the divergence rule's only
            others = [a for a in admissible if a != "inform-divergent-belief"]  # by its rule
            chosen = (others or list(admissible))[0]
        return chosen

    def _preferences(self, s: SummaryState) -> tuple[str, ...]:
        """The actions the rules prefer in this state, best first."""
        c = self.config
        if s.last_user_act == "none" and s.turn == 0:
            return ("greet",)
        if s.last_user_act == "bye":
            return ("bye",)
        if s.last_user_act in ("null", "repeat"):
            return ("repeat",)
        rules: list[str] = []
        if s.h_status == "requested":
            rules.append("inform")
        if self.belief_aware and s.d_status == "divergent" and s.b_top >= c.divergence_threshold:
            rules.append("inform-divergent-belief")
        if s.p_status == "unique":
            if s.h_status == "grounded" and s.b_top >= c.execute_threshold:
                rules += ["execute", "request", "offer"]
            elif s.h_status == "grounded":  # the object is agreed; the command is in doubt
                rules += ["confirm", "request", "execute"]
            elif s.b_top >= c.offer_threshold:
                rules += ["offer", "request"]
            elif s.b_top >= c.confirm_threshold:
                rules += ["confirm", "offer", "request"]
            else:
                rules += ["request", "confirm"]
        elif s.p_status == "non-unique":
            if s.b_top >= c.offer_threshold:
                rules += ["select", "request", "offer", "confirm"]
            elif s.b_top >= c.confirm_threshold:
                rules += ["confirm", "select", "request"]
            else:
                rules += ["request", "confirm"]
        else:
            if s.b_top >= c.offer_threshold:
                rules += ["inform", "request", "confirm"]
            elif s.b_top >= c.confirm_threshold:
                rules += ["confirm", "inform", "request"]
            else:
                rules += ["request", "confirm", "inform"]
        return tuple(rules)
