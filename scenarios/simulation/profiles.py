"""Simulated user profiles: how a user speaks, not what she wants.

The reference study had six real users who differed in how they talked to the robot; the
experiment (docs/experiment.md) replaces them with six simulated profiles that vary the same
dimensions: how much a user says at once, whether she points, how she answers confirmations, how
patient she is, and how readily she accepts that her belief was wrong. Two further "expert"
profiles behave consistently (every random choice made the same way, a low error rate) for
training learnt policies, as the study trained on two expert users.

A profile never says which object a user wants or where she believes it is: the goal comes from
the task (`scenarios.simulation.tasks`) and the description from her own belief graph
(`scenarios.simulation.user`). Profiles are not tuned in favour of any dialogue manager: every value
below is a plausible way of talking, chosen before any configuration was run.

>>> TEST_PROFILES[0].name
'terse'
>>> len(TEST_PROFILES), len(EXPERT_PROFILES)
(6, 2)
>>> profile("expert-a").p_revise
1.0
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from ontology.errors import BahisError, UnknownNameError

REFERENCES = ("location", "attributes")
"""How a user first picks out the object: by where she believes it is ("the book on my bedside
table") or by its static attributes ("the brown book")."""


class ProfileError(BahisError, ValueError):
    """A user profile field is out of range."""


@dataclass(frozen=True)
class UserProfile:
    """How one simulated user talks.

    Attributes:
        name: the profile's id (``terse``, ``expert-a`` ...).
        first_items: how many items of her object description (type, location, attributes,
            room) she gives in her opening request; the command itself and a move's
            destination are always said.
        items_per_turn: the most slot items she says in one later turn (answers included):
            the agenda is popped until this budget is spent.
        reference: ``"location"`` (her believed location comes right after the type) or
            ``"attributes"`` (static attributes come first).
        pointing: the probability that she points, in a turn where she describes the object,
            at the object (when she sees it) or at the landmark she believes it is on (when
            she sees that); 0 never points.
        corrections: when she says no (to a confirmation, an offer, a selection) she gives the
            right value as well ("no, the brown one"); False: a bare "no".
        affirm_items: when she says yes to a confirmation she repeats the confirmed values
            ("yes, the brown book"); False: a bare "yes".
        patience: how many repeated system acts she tolerates; the next one makes her give up.
        p_revise: the probability that she accepts the robot's statement that her belief is
            wrong (inform-divergent-belief); otherwise she insists on it once more.
        max_turns: the hard cap on system turns after which she hangs up.
        error_rate: None uses the run's semantic error rate; a number overrides it (the expert
            users talk to the robot through a clean channel).
    """

    name: str
    first_items: int = 2
    items_per_turn: int = 2
    reference: str = "location"
    pointing: float = 0.0
    corrections: bool = True
    affirm_items: bool = False
    patience: int = 3
    p_revise: float = 0.9
    max_turns: int = 20
    error_rate: float | None = None

    def __post_init__(self) -> None:
        for field_name in ("first_items", "items_per_turn", "max_turns"):
            value = getattr(self, field_name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ProfileError(
                    f"UserProfile {self.name}: {field_name} must be an integer >= 1, got {value!r}"
                )
        if not isinstance(self.patience, int) or self.patience < 0:
            raise ProfileError(
                f"UserProfile {self.name}: patience must be an integer >= 0, got {self.patience!r}"
            )
        if self.reference not in REFERENCES:
            raise ProfileError(
                f"UserProfile {self.name}: reference must be one of {', '.join(REFERENCES)}, "
                f"got {self.reference!r}"
            )
        probabilities = {"pointing": self.pointing, "p_revise": self.p_revise}
        if self.error_rate is not None:
            probabilities["error_rate"] = self.error_rate
        for field_name, value in probabilities.items():
            if not isinstance(value, (int, float)) or not 0.0 <= value <= 1.0:
                raise ProfileError(
                    f"UserProfile {self.name}: {field_name} must be in [0, 1], got {value!r}"
                )

    def as_dict(self) -> dict[str, object]:
        """The fields as plain values (logged with every dialogue)."""
        return asdict(self)

    def channel_error_rate(self, run_rate: float) -> float:
        """The semantic error rate this user is heard with: her own, else the run's."""
        return self.error_rate if self.error_rate is not None else run_rate

    @property
    def consistent(self) -> bool:
        """Whether every random choice of this user is made the same way (an expert)."""
        return self.pointing in (0.0, 1.0) and self.p_revise in (0.0, 1.0)


TEST_PROFILES: tuple[UserProfile, ...] = (
    UserProfile("terse", first_items=1, items_per_turn=1, reference="location",
                corrections=False, patience=3, p_revise=0.8),
    UserProfile("verbose", first_items=4, items_per_turn=3, reference="location",
                affirm_items=True, patience=4, p_revise=0.9),
    UserProfile("pointer", first_items=1, items_per_turn=2, reference="location",
                pointing=0.8, patience=3, p_revise=0.9),
    UserProfile("impatient", first_items=2, items_per_turn=2, reference="attributes",
                patience=2, p_revise=0.7),
    UserProfile("patient", first_items=2, items_per_turn=1, reference="location",
                corrections=False, patience=6, p_revise=1.0),
    UserProfile("mixed", first_items=3, items_per_turn=2, reference="attributes",
                pointing=0.3, affirm_items=True, patience=4, p_revise=0.8),
)
"""The six test users of the experiment, used round-robin over the dialogues of a run."""

EXPERT_PROFILES: tuple[UserProfile, ...] = (
    UserProfile("expert-a", first_items=2, items_per_turn=2, reference="location",
                patience=6, p_revise=1.0, error_rate=0.05),
    UserProfile("expert-b", first_items=3, items_per_turn=3, reference="attributes",
                affirm_items=True, patience=6, p_revise=1.0, error_rate=0.05),
)
"""The two consistent training users: no random choices, a low error rate."""

PROFILES: dict[str, UserProfile] = {p.name: p for p in (*TEST_PROFILES, *EXPERT_PROFILES)}


def profile(name: str) -> UserProfile:
    """A bundled profile by name; unknown names raise with a did-you-mean."""
    try:
        return PROFILES[name]
    except KeyError:
        raise UnknownNameError("user profile", name, PROFILES) from None


__all__ = [
    "EXPERT_PROFILES",
    "PROFILES",
    "REFERENCES",
    "TEST_PROFILES",
    "ProfileError",
    "UserProfile",
    "profile",
]
