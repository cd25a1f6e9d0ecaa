"""Property-based study configs (Hypothesis), as tests/unit/test_input_properties.py does for scenes.

Whatever a study config holds (known and unknown keys, strings with shell syntax, quotes, unicode and
path tricks, numbers including NaN and infinity, nested lists and mappings), reading it with the
project's strict reader and validating it gives a mapping or one InputError: never another exception.
A config that validates has scene names that are plain file names. Random text given to the reader
is a value or an InputError, too.
"""

from __future__ import annotations

import math
import re

import pytest
import yaml

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from dfpipe.errors import InputError  # noqa: E402
from dfpipe.io.yaml_input import loads  # noqa: E402
from dfpipe.scene import validate  # noqa: E402
from dfpipe.workflow_guard import NAME_PATTERN  # noqa: E402

NASTY = ["$(touch X)", "`touch X`", "; rm -rf ~", "a b", "'q'", '"dq"', "é\u00e8\u4e2d", "..", ".", "../../etc",
         "/abs/path", "=HYPERLINK(1)", "", "\n", "x" * 300, "${HOME}", "~"]
text = st.one_of(st.sampled_from(NASTY), st.text(max_size=20))
number = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**6, 10**6),
                   st.sampled_from([math.nan, math.inf, 0, -1, 10**30]))
leaf = st.one_of(text, number, st.booleans(), st.none())
value = st.recursive(leaf, lambda kids: st.one_of(st.lists(kids, max_size=4),
                                                  st.dictionaries(text, kids, max_size=4)), max_leaves=12)
KEYS = ["study", "scenes", "scene_dir", "numba_cache_dir", "rheology", "capture", "report", "junk"]
config = st.fixed_dictionaries({"scenes": st.one_of(st.lists(text, min_size=1, max_size=3), value)},
                               optional={k: st.one_of(text, value) for k in KEYS if k != "scenes"})


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(config)
def test_study_config_is_a_mapping_or_one_input_error(cfg):
    try:
        doc = loads(yaml.safe_dump(cfg, allow_unicode=True), "study.yaml")
    except InputError:
        return
    try:
        study = validate(doc, "config.schema.yaml", "study.yaml")
    except InputError as exc:
        assert "\n" not in str(exc)
        return
    assert all(re.match(NAME_PATTERN, s) for s in study["scenes"])


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet=st.sampled_from(list("ab:- &*[]{},'\"!\n\t#%@|>?1.")), max_size=60))
def test_random_text_is_a_value_or_one_input_error(t):
    try:
        loads(t, "random.yaml")
    except InputError as exc:
        assert str(exc).startswith("random.yaml")
