"""The belief-aware HIS dialogue manager: dialogue acts, partitions from the ontology, belief
update, summary space, policies, and language in and out from the ontology's labels.

>>> from his import DialogueManager, DialogueConfig, make_policy
>>> make_policy("hdc").name
'hdc'

One concept per module: what the manager needs from the knowledge base (``kb_protocol``:
`DialogueKB`, `LanguageKB`), the task model (``taskmodel``: slots and values from the Domain
and the KB), partitions (``partitions``), grounding histories (``history``), matching against the
KB with its caches (``matching``), the belief and its update (``belief``), the summary space
(``summary``), summary actions with the compatibility test and mapping (``actions``), the
policy interface and registry (``policy``), the handcrafted rules (``handcrafted``), the
manager (``manager``), its config (``config``); the language helper's ``acts``, ``lexicon``,
``parser``, ``generator``, ``gesture``; the learnt policies (``learnt``, ``ktd``).

Where the mechanics deviate from HIS as published, the module says why: the object identity
slot and the identity rule (``taskmodel``, ``matching``); split priors, smoothing, per-item ε,
acceptance without a "yes", a uniform act-type prior (``belief``); b(top) over goals and the
user-view p-status when divergent (``summary``).
"""

from his.acts import DialogueAct, Hypothesis, Item, NBest
from his.config import DialogueConfig
from his.errors import DialogueError, PolicyError
from his.generator import Generator
from his.lexicon import Lexicon
from his.manager import Command, DialogueManager, SystemTurn
from his.parser import Parser
from his.policy import Policy, make_policy, policy_names
from his.summary import SUMMARY_ACTIONS, SUMMARY_SIGNATURE, SummaryState

__all__ = [
    "SUMMARY_ACTIONS",
    "SUMMARY_SIGNATURE",
    "Command",
    "DialogueAct",
    "DialogueConfig",
    "DialogueError",
    "DialogueManager",
    "Generator",
    "Hypothesis",
    "Item",
    "Lexicon",
    "NBest",
    "Parser",
    "Policy",
    "PolicyError",
    "SummaryState",
    "SystemTurn",
    "make_policy",
    "policy_names",
]
