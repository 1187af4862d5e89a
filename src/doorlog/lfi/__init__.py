"""Learning from interpretations: ``learn(program, examples)`` (see :mod:`.learner`)."""

from doorlog.lfi.examples import Example, Skipped, parse_examples, read_examples
from doorlog.lfi.learner import LearnResult, learn

__all__ = ["Example", "LearnResult", "Skipped", "learn", "parse_examples", "read_examples"]
