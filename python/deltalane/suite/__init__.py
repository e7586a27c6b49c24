"""Scenario suites: a template scenario and graded ranges that generate N scenarios from a seed.

``suite.file`` reads and checks a suite file (``suites/*.toml``; every problem named with the file
and field), ``suite.generate`` makes scenario ``i`` of a suite as the TOML text of a normal
scenario file and compiles it with the same loader as any file (``scenario_from_str``), and
``suite.toml_text`` writes that text. The format and the difficulty grading are in
``docs/suites.md``.
"""

from deltalane.suite.file import Suite, load_suite
from deltalane.suite.generate import Generated, generate, generate_all

__all__ = ["Generated", "Suite", "generate", "generate_all", "load_suite"]
