"""Speech in and out, offline: the domain's language model, recognition, synthesis, audio.

The recogniser's vocabulary and word statistics are generated from the loaded domain
(`scenarios.app.speech.language`): the ontology's labels and synonyms, the task model's
commands, the scenario's individuals and the function-word file, so a new ontology gets its
recogniser with no code. pocketsphinx (`scenarios.app.speech.recognition`) turns a recording into
an N-best list of word strings with normalised confidences; `scenarios.app.speech.understanding`
parses each of them and combines them into the dialogue manager's N-best list of acts.
espeak-ng (`scenarios.app.speech.synthesis`) speaks the system's turns. Both are optional
dependencies: they fail on use, with a one-line message saying what to install, never on import.
"""
