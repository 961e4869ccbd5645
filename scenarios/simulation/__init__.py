"""Simulated dialogues: who speaks, what they want, how they are heard, and how it is scored.

The flow of one dialogue (`runner.DialogueRunner`): a task is drawn (`tasks`: classic or
false-belief), a user profile picked (`profiles`), an agenda-based user (`user`) says acts in
words (`utterances`) through a noisy channel (`channel`) to the dialogue manager; the command is
scored (`metrics`), against the oracle and random bounds (`bounds`), and in a logged run
carried out in the world (`scenarios.world.execution`).
"""
