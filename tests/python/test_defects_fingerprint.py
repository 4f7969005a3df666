# SPDX-License-Identifier: MIT
"""Issue 21 (6): a configuration's identity is what its JSON says.

From ``paper-adaptive``, stage b switched to ``law = "scaled"`` keeps its
paper ``gain`` (2.6) in the object; its JSON drops it, and read back the
stage holds the default (2.44). The JSON was the same but the fingerprints
differed, so a saved state was refused, and ``emit c`` wrote another gain.
Now the fingerprint hashes fixed values (the defaults) for a scaled stage's
paper fields (``gain``, ``epsilon``, ``hp_order``, ``hp_cutoff_hz``) and the
emitters write the defaults for the fields a stage's law does not use; the
paper states keep their fingerprints. The NumPy reference only (no compiled
module): the C++ side is tests/cpp/test_config.cpp and test_firmware.cpp.
"""

import numpy as np
import pytest

from sidiff.config import Config, preset
from sidiff.emit import emit
from sidiff.reference import ReferenceCascade, config_fingerprint


def _edited():
    c = preset("paper-adaptive")
    c.stages.b.adaptation.law = "scaled"
    return c


def test_the_same_json_has_the_same_fingerprint():
    edited = _edited()
    reloaded = Config.from_json(edited.to_json())
    assert edited.to_json() == reloaded.to_json()
    assert edited.stages.b.adaptation.gain == 2.6 and reloaded.stages.b.adaptation.gain == 2.44
    assert config_fingerprint(edited) == config_fingerprint(reloaded) == "a8db8d2bb046a15c"


@pytest.mark.parametrize("field,value", [("gain", 9.0), ("epsilon", 0.5), ("hp_order", 2), ("hp_cutoff_hz", 0.1)])
def test_a_scaled_stage_s_paper_fields_are_not_hashed(field, value):
    c = _edited()
    before = config_fingerprint(c)
    setattr(c.stages.b.adaptation, field, value)
    assert config_fingerprint(c) == before


def test_what_the_json_carries_still_counts():
    c = _edited()
    before = config_fingerprint(c)
    c.stages.b.adaptation.noise_ref *= 2.0      # the scaled stage's own field
    assert config_fingerprint(c) != before
    c = _edited()
    c.stages.a.adaptation.gain = 2.6            # a paper stage's gain
    assert config_fingerprint(c) != before


def test_paper_and_scaled_fingerprints_are_unchanged():
    # The values before the fix (and the C++ library's: tests/cpp/test_config.cpp).
    assert config_fingerprint(preset("paper-adaptive")) == "9b19805af0b44588"
    assert config_fingerprint(preset("paper-constant")) == "1e7725abc471c4c6"
    assert config_fingerprint(preset("scaled", h=0.01)) == "386140184f1306f5"


def test_a_state_saved_before_the_json_round_trip_restores_after_it():
    edited = _edited()
    a = ReferenceCascade(edited)
    a.process(np.sin(np.linspace(0.0, 3.0, 40)))
    b = ReferenceCascade(Config.from_json(edited.to_json()))
    b.set_state(a.get_state())                   # refused before: config_mismatch
    assert b.get_state() == a.get_state()


@pytest.mark.parametrize("lang", ["c", "cpp", "stream"])
def test_emitted_code_is_the_same_for_the_same_json(lang):
    edited = _edited()
    edited.stages.a.adaptation.clip = 9.0        # a paper stage's unused scaled-law field
    reloaded = Config.from_json(edited.to_json())
    assert emit(edited, lang) == emit(reloaded, lang)
    if lang == "c":
        assert ".gain = 2.44," in emit(edited, lang).split(".b = {")[1]
