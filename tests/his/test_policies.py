"""The policy interface, the registry, and the handcrafted rules HDC and BA-HDC."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from his import DialogueConfig, Policy, SummaryState, make_policy, policy_names
from his.errors import PolicyError, UnknownNameError
from his.handcrafted import HandcraftedPolicy
from his.history import H_STATUS
from his.summary import D_STATUS, P_STATUS, SUMMARY_ACTIONS, USER_ACT_TYPES

states = st.builds(
    SummaryState,
    b_top=st.floats(0.0, 1.0),
    b_second=st.floats(0.0, 1.0),
    last_user_act=st.sampled_from(USER_ACT_TYPES),
    p_status=st.sampled_from(P_STATUS),
    h_status=st.sampled_from(H_STATUS),
    d_status=st.sampled_from(D_STATUS),
    turn=st.integers(0, 30),
)
admissible_sets = st.lists(st.sampled_from(SUMMARY_ACTIONS), min_size=1, unique=True)


def test_registry_names_and_did_you_mean() -> None:
    assert {"hdc", "ba-hdc", "learnt", "ba-learnt"} <= set(policy_names())
    hdc, ba = make_policy("hdc"), make_policy("BA-HDC")
    assert isinstance(hdc, HandcraftedPolicy) and hdc.name == "hdc" and not hdc.belief_aware
    assert ba.name == "ba-hdc" and ba.belief_aware
    with pytest.raises(UnknownNameError, match="did you mean ba-hdc"):
        make_policy("ba-hcd")


def test_thresholds_come_from_the_config() -> None:
    strict = make_policy("hdc", config=DialogueConfig(execute_threshold=0.99))
    state = SummaryState(0.95, 0.01, "affirm", "unique", "grounded")
    admissible = ["confirm", "offer", "execute", "bye"]
    assert make_policy("hdc").act(state, admissible) == "execute"
    assert strict.act(state, admissible) == "confirm"  # the command is still in doubt


class Always(Policy):
    name = "always-execute"

    def _act(self, state: SummaryState, admissible: tuple[str, ...]) -> str:
        return "execute"


def test_act_refuses_an_inadmissible_choice_and_bad_input() -> None:
    state = SummaryState(0.9, 0.0, "inform", "unique", "informed")
    assert Always().act(state, ["execute"]) == "execute"
    with pytest.raises(PolicyError, match="not admissible"):
        Always().act(state, ["offer", "bye"])
    with pytest.raises(PolicyError, match="no admissible"):
        make_policy("hdc").act(state, [])
    with pytest.raises(PolicyError, match="unknown summary action"):
        make_policy("hdc").act(state, ["dance"])


@settings(max_examples=400, deadline=None)
@given(state=states, admissible=admissible_sets)
def test_handcrafted_always_answer_admissibly_and_deterministically(state, admissible) -> None:
    for name in ("hdc", "ba-hdc"):
        policy = make_policy(name)
        first = policy.act(state, admissible)
        assert first in admissible
        assert make_policy(name).act(state, admissible) == first


@settings(max_examples=400, deadline=None)
@given(state=states, admissible=admissible_sets)
def test_ba_hdc_is_hdc_without_a_divergence(state, admissible) -> None:
    hdc, ba = make_policy("hdc"), make_policy("ba-hdc")
    if state.d_status != "divergent":
        assert ba.act(state, admissible) == hdc.act(state, admissible)
    if "inform-divergent-belief" in admissible and len(admissible) > 1:
        assert hdc.act(state, admissible) != "inform-divergent-belief"


@pytest.mark.parametrize(
    "state, admissible, expected",
    [
        (SummaryState(1.0, 0.0, "none", "non-unique", "none"), ["greet"], "greet"),
        (SummaryState(0.5, 0.2, "bye", "unique", "informed"), ["offer", "bye"], "bye"),
        (SummaryState(0.9, 0.0, "null", "unique", "informed"), ["offer", "repeat", "bye"],
         "repeat"),
        (SummaryState(0.95, 0.02, "inform", "unique", "informed"), ["offer", "execute", "bye"],
         "offer"),
        (SummaryState(0.95, 0.02, "affirm", "unique", "grounded"), ["offer", "execute", "bye"],
         "execute"),
        (SummaryState(0.45, 0.4, "inform", "unique", "informed"),
         ["confirm", "offer", "execute", "bye"], "confirm"),
        (SummaryState(0.9, 0.05, "inform", "non-unique", "informed"),
         ["request", "select", "bye"], "select"),
        (SummaryState(0.9, 0.05, "inform", "none", "informed"),
         ["request", "confirm", "inform", "bye"], "inform"),
        (SummaryState(0.9, 0.05, "request", "unique", "requested"),
         ["offer", "inform", "bye"], "inform"),
    ],
)
def test_hdc_rules(state, admissible, expected) -> None:
    assert make_policy("hdc").act(state, admissible) == expected


def test_ba_hdc_states_a_divergence_first() -> None:
    state = SummaryState(0.95, 0.03, "inform", "unique", "informed", "divergent")
    admissible = ["offer", "execute", "inform-divergent-belief", "bye"]
    assert make_policy("ba-hdc").act(state, admissible) == "inform-divergent-belief"
    assert make_policy("hdc").act(state, admissible) == "offer"
    unsure = SummaryState(0.4, 0.3, "inform", "unique", "informed", "divergent")
    assert make_policy("ba-hdc").act(unsure, admissible) != "inform-divergent-belief"
