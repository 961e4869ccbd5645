"""The scenario format: a YAML file read with its line numbers, checked field by field, and
turned into a `Scenario` (`scenarios.format.model`).

The flow of a file: `yaml_lines` composes the YAML into nodes that remember their lines;
`fields` reads typed values out of them; `context` collects every problem (with file, line,
field and a did-you-mean) and resolves ids; `parse_world` reads the geometry, the agents and the
individuals, `parse_script` the events, beliefs and tasks; `loader` puts it together
(`load_scenario`, `validate_scenario`, the bundled scenarios).
"""
