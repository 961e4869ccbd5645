"""The application: the ``bahis`` command (`cli`) and what its commands show — the demo, the
chat, the floor plan, the tables of facts and divergences, and file validation."""
