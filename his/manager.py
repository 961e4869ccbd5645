"""`DialogueManager`: one situated dialogue with one user, from her words to the robot's command.

A turn is: parse the utterance into an N-best list of user acts (his/parser.py), update the
HIS belief (his/belief.py), summarise it (his/summary.py), let the policy choose a summary
action among the admissible ones (his/actions.py), map it to a system act, say it
(his/generator.py) and, for an ``execute``, hand back the `Command`. The manager sees the world
only through the knowledge base, so the same code runs on a simulated flat and on a robot whose
KB is fed by perception.

When the system has told the user where an object really is (an inform-divergent-belief, or
an inform) and she accepts it, the manager updates her graph through `kb.tell` (provenance
"told"): the robot informed her, so she now believes it.

The three steps `observe`, `admissible` and `perform` are public, so a learning environment
(the Gymnasium one) can put its own agent between them; `respond` is the three in a row with
the policy.

The task model and the lexicon are read from the KB once, at construction: rebuild the manager
when individuals are added. `start` (a new dialogue) and `refresh` check whether the dynamic
graphs changed (`kb.revision`, no query) and read again only a graph in a state not seen
before (his/matching.py), so a new dialogue on an unchanged world costs no query.

Example: the false-belief situation of the study (ALICE saw the books before the robot's
view of them was swapped; tests/his/dialogue_world.py builds the whole flat):

>>> from kb import KnowledgeBase
>>> from ontology import load_domain
>>> kb = KnowledgeBase(load_domain("flat"))
>>> kb.add_robot("ROBOT"); kb.add_human("ALICE")
>>> _ = kb.update_robot({"BROWN_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")],
...                      "RED_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")]}, step=2)
>>> _ = kb.perceive("ALICE", {"BROWN_BOOK": [("isOn", "BEDSIDE_TABLE"), ("isIn", "BEDROOM")],
...                           "RED_BOOK": [("isOn", "KITCHEN_TABLE"), ("isIn", "KITCHEN")]}, step=1)
>>> from his import DialogueConfig, make_policy
>>> manager = DialogueManager(kb, kb.domain, "ALICE", make_policy("ba-hdc"),
...                           DialogueConfig(belief_aware=True))
>>> manager.start().text
'Hello! What can I do for you?'
>>> manager.respond("bring me the book on my bedside table").text
'The brown book is not on the bedside table, it has been moved to the kitchen.'
>>> manager.respond("ok, bring it to me").executed
Command(action='bring', object='BROWN_BOOK', to='ALICE')
>>> kb.value("ALICE", "BROWN_BOOK", "isOn")  # she accepted: told where it is
'KITCHEN_TABLE'
"""

from __future__ import annotations

import operator
from dataclasses import dataclass

from his.actions import NONE, Mapped, Mapper, Memory
from his.acts import DialogueAct, NBest
from his.belief import BeliefState
from his.config import DialogueConfig
from his.errors import DialogueError, PolicyError, UnknownNameError
from his.generator import GenerationContext, Generator
from his.kb_protocol import DialogueKB
from his.lexicon import Lexicon
from his.matching import Matcher
from his.parser import Parser
from his.policy import Policy
from his.summary import BeliefAnalysis, SummaryState, summarise_belief
from his.taskmodel import TaskModel
from ontology.domain import Domain
from ontology.errors import BahisError

_SILENT = ("null", "repeat")
"""User act types that are no reaction to what the system said (the tell waits)."""


@dataclass(frozen=True)
class Command:
    """What the robot is to do: ``bring`` an object to the user, or ``move`` it somewhere.

    Attributes:
        action: ``"bring"`` or ``"move"``.
        object: the object's id.
        to: the user's id (bring) or the destination's (move).
    """

    action: str
    object: str
    to: str

    def as_dict(self) -> dict[str, str]:
        """The ``executed`` object of ``chat --json``."""
        return {"action": self.action, "object": self.object, "to": self.to}


@dataclass(frozen=True)
class SystemTurn:
    """One system turn.

    Attributes:
        turn: its number (the greeting is 1).
        summary_action: what the policy chose.
        act: the system act it was mapped to.
        text: what the robot says.
        executed: the command, when the turn executes one.
        state: the summary state the policy chose from.
        done: the dialogue ended with this turn (an execute or a goodbye).
    """

    turn: int
    summary_action: str
    act: DialogueAct
    text: str
    executed: Command | None
    state: SummaryState
    done: bool = False

    def as_json(self) -> dict[str, object]:
        """The ``chat --json`` object (docs/cli.md)."""
        return {
            "turn": self.turn,
            "summary_action": self.summary_action,
            "act": str(self.act),
            "text": self.text,
            "executed": self.executed.as_dict() if self.executed else None,
        }


class DialogueManager:
    """The belief-aware HIS dialogue manager for one user.

    Args:
        kb: the knowledge base (`kb.KnowledgeBase`, or anything that is a `DialogueKB`).
        domain: the `Domain` the KB was built from (slots, values and words come from it).
        user: the id of the human the robot talks to (one of ``kb.humans``).
        policy: the policy (`his.policy.make_policy`).
        config: belief state and rule parameters; by default belief-aware exactly when the
            policy is.
        parser: the parser of user utterances; built from the KB's lexicon when None.
        generator: the generator of system sentences; built when None.
        step: the world's event step at which the dialogue happens (provenance of what the
            robot tells the user).

    Raises:
        UnknownNameError: ``user`` is not a human of the knowledge base.
        DialogueError: a belief-aware policy with a config that is not belief-aware.
    """

    def __init__(
        self,
        kb: DialogueKB,
        domain: Domain,
        user: str,
        policy: Policy,
        config: DialogueConfig | None = None,
        *,
        parser: Parser | None = None,
        generator: Generator | None = None,
        step: int = 0,
    ) -> None:
        humans = tuple(kb.humans)
        if user not in humans:
            raise UnknownNameError("user", str(user), humans)
        if not isinstance(policy, Policy):
            raise DialogueError(f"policy must be a his.Policy, got {type(policy).__name__}")
        config = config or DialogueConfig(belief_aware=policy.belief_aware)
        if policy.belief_aware and not config.belief_aware:
            raise DialogueError(
                f"policy {policy.name!r} reads the d-status: it needs "
                f"DialogueConfig(belief_aware=True)"
            )
        try:
            self._step = operator.index(step)
        except TypeError:
            raise DialogueError(f"step must be a non-negative integer, got {step!r}") from None
        if self._step < 0:
            raise DialogueError(f"step must be a non-negative integer, got {step!r}")
        self.kb = kb
        self.domain = domain
        self.user = user
        self.policy = policy
        self.config = config
        self.model = TaskModel.from_kb(kb, domain)
        self.matcher = Matcher(kb, self.model, user)
        self.belief = BeliefState(self.model, self.matcher, config)
        self.mapper = Mapper(self.model, self.matcher, config.belief_aware)
        if parser is None or generator is None:
            lexicon = Lexicon.from_kb(kb, domain)
            parser = parser or Parser(lexicon)
            generator = generator or Generator(domain, kb, lexicon=lexicon)
        self.parser = parser
        self.generator = generator
        self._context = GenerationContext(user=user)
        self._reset()

    # ------------------------------------------------------------------ lifecycle
    def _reset(self) -> None:
        self.belief.reset()
        self.memory = Memory()
        self.turns: list[SystemTurn] = []
        self.told: list[tuple[str, tuple[tuple[str, str], ...]]] = []
        self._pending: tuple[str, tuple[tuple[str, str], ...]] | None = None
        self._done = False
        self._summarise()

    def start(self) -> SystemTurn:
        """Begin a new dialogue (forgetting any previous one): the robot's greeting.

        What the KB changed since the last dialogue is seen; what it did not is not read
        again (see the module docstring)."""
        self.matcher.refresh()
        self._reset()
        return self.perform(self.policy.act(self._state, self.admissible()))

    def refresh(self) -> None:
        """See what changed in the knowledge base (call it when the world changed during a
        dialogue: between refreshes the manager keeps what it read)."""
        self.matcher.refresh()
        self._summarise()

    @property
    def done(self) -> bool:
        """Whether the dialogue has ended (the robot executed a command or said goodbye)."""
        return self._done

    @property
    def state(self) -> SummaryState:
        """The current summary state."""
        return self._state

    @property
    def analysis(self) -> BeliefAnalysis:
        """The analysis behind the summary state (top partitions, matches), for inspection."""
        return self._analysis

    # ------------------------------------------------------------------ one turn
    def respond(self, user_input: str | NBest, pointing: str | None = None) -> SystemTurn:
        """The robot's answer to one user turn.

        Args:
            user_input: what the user said (parsed here), or an N-best list of user acts
                (from a simulated user or a speech recogniser).
            pointing: an individual the user points at (``@ID`` tokens in the text work too).

        Raises:
            DialogueError: the dialogue is over (`done`): call `start` for a new one.
        """
        self.observe(user_input, pointing)
        if self.memory.turn >= self.config.max_turns:
            return self.perform("bye")
        return self.perform(self.policy.act(self._state, self.admissible()))

    def observe(self, user_input: str | NBest, pointing: str | None = None) -> SummaryState:
        """Update the belief with one user turn; returns the new summary state."""
        if self._done:
            raise DialogueError("the dialogue is over: call start() to begin a new one")
        nbest = self._nbest(user_input, pointing)
        self.memory.started = True
        self.belief.update(nbest, self.memory.last_act)
        self._tell_if_accepted(nbest)
        self._summarise()
        return self._state

    def admissible(self) -> list[str]:
        """The summary actions the compatibility test allows now."""
        return self.mapper.admissible(self._state, self._analysis, self.memory)

    def perform(self, summary_action: str) -> SystemTurn:
        """Map a summary action to a system act, say it, and execute it if it is a command.

        Raises:
            PolicyError: the action is not admissible now (the turn cap's goodbye always is).
            DialogueError: the dialogue is over.
        """
        if self._done:
            raise DialogueError("the dialogue is over: call start() to begin a new one")
        admissible = self.admissible()
        if summary_action not in admissible and summary_action != "bye":
            raise PolicyError(
                f"summary action {summary_action!r} is not admissible now "
                f"(admissible: {', '.join(admissible)})"
            )
        state, analysis = self._state, self._analysis
        mapped: Mapped = self.mapper.act(summary_action, analysis, self.memory)
        if summary_action == "inform-divergent-belief":
            self.memory.denied.add(mapped.act.value("object") or "")
        if mapped.act.type == "inform" and mapped.act.value("object") == NONE:
            self.memory.unmatched.add(analysis.top.key)
        if summary_action != "repeat":
            self._pending = mapped.tell
        text = self.generator.text(mapped.act, self._context)
        if summary_action == "repeat" and state.last_user_act == "null":
            text = f"{self.generator.text(DialogueAct.null(), self._context)} {text}"
        self.memory.turn += 1
        self.memory.started = True
        self.memory.last_act = mapped.act
        command = None
        if mapped.command is not None:
            action, thing, to = mapped.command
            command = Command(action, thing, to or self.user)
        self._done = command is not None or mapped.act.type == "bye"
        turn = SystemTurn(
            turn=self.memory.turn,
            summary_action=summary_action,
            act=mapped.act,
            text=text,
            executed=command,
            state=state,
            done=self._done,
        )
        self.turns.append(turn)
        return turn

    # ------------------------------------------------------------------ helpers
    def _nbest(self, user_input: str | NBest, pointing: str | None) -> NBest:
        if isinstance(user_input, NBest):
            return user_input
        if not isinstance(user_input, str):
            return NBest()
        try:
            return self.parser.parse(user_input, pointing)
        except BahisError:  # the parser promises never to raise on text; be safe anyway
            return NBest()

    def _summarise(self) -> None:
        self._state, self._analysis = summarise_belief(
            self.belief, self.matcher, self.config.belief_aware, self.memory.turn
        )

    def _tell_if_accepted(self, nbest: NBest) -> None:
        """Tell the user what the system stated, once she accepts it (or drop it when she
        rejects it); a turn that is no reaction (not understood, "pardon?") keeps it waiting."""
        if self._pending is None:
            return
        best = nbest.best
        if best.type in _SILENT:
            return
        thing, facts = self._pending
        self._pending = None
        accepted = self.belief.observation.accepts(best, self.memory.last_act)
        if accepted != thing or best.type not in ("affirm", "inform"):
            return
        cause = f"dialogue turn {self.memory.turn}: the robot told {self.user} where {thing} is"
        self.kb.tell(self.user, {thing: list(facts)}, self._step, cause)
        self.told.append((thing, facts))
        self.matcher.refresh()
