# SPDX-License-Identifier: MIT
"""Saved states carry a fingerprint of the configuration and the scalar type
(docs/api.md, "Saved states"): one state schema, checked the same way by the
C++ objects (through the bindings), the bank and the NumPy references.

- C++ double and the reference compute the same fingerprint, independently,
  so their states interchange; float has another one;
- a state of another configuration or scalar is refused naming state.config
  and changes nothing;
- malformed states are refused with a ValueError naming the key (no
  RuntimeError or TypeError): steps 2**64, 1.5, seeded 'no', hp None, a
  negative r, a missing or garbled config.
"""

import copy

import numpy as np
import pytest

from sidiff import Bank, Cascade, ReferenceCascade, preset
from sidiff.baselines import METHODS, default_config, make
from sidiff.reference import config_fingerprint

Y = np.sin(np.linspace(0.0, 3.0, 40))


def _objects(name):
    c = preset(name)
    objs = {"double": Cascade(c), "float": Cascade(c, np.float32), "reference": ReferenceCascade(c)}
    for o in objs.values():
        o.process(Y)
    return c, objs


def _random_configs(n):
    rng = np.random.default_rng(3)
    for _ in range(n):
        c = preset("paper-adaptive" if rng.random() < 0.7 else "paper-constant")
        c.h = float(rng.choice([0.001, 0.01, 0.2]))
        for st in (c.stages.a, c.stages.b):
            st.lambda1, st.lambda2 = float(rng.uniform(0.5, 5)), float(rng.uniform(0.1, 3))
            st.alpha, st.theta = float(rng.uniform(0, 0.99)), float(rng.uniform(0, 1))
            if st.adaptation is not None:
                st.adaptation.epsilon = float(10 ** rng.uniform(-6, -2))
                st.adaptation.tau = max(c.h, st.adaptation.tau)
                st.adaptation.hp_order = int(rng.integers(1, 9))
                st.adaptation.lp = str(rng.choice(["euler", "exact"]))
        c.projector = str(rng.choice(["continuous", "printed"]))
        c.init = str(rng.choice(["first_sample", "zero"]))
        yield c.validate()


def test_cpp_and_the_reference_compute_the_same_fingerprint_independently():
    seen = set()
    for c in _random_configs(40):
        fp = Cascade(c).get_state()["config"]
        assert fp == ReferenceCascade(c).get_state()["config"] == config_fingerprint(c)
        seen.add(fp)
    assert len(seen) == 40                   # 40 different configurations, 40 fingerprints


@pytest.mark.parametrize("name", ["paper-constant", "paper-adaptive"])
def test_double_and_reference_states_interchange_float_is_refused(name):
    c, o = _objects(name)
    o["reference"].set_state(o["double"].get_state())
    o["double"].set_state(o["reference"].get_state())
    assert o["float"].get_state()["config"] != o["double"].get_state()["config"]
    for src, dst in (("double", "float"), ("float", "double"), ("float", "reference")):
        before = o[dst].get_state()
        with pytest.raises(ValueError, match=r"^state\.config: saved by an object of another configuration"):
            o[dst].set_state(o[src].get_state())
        assert o[dst].get_state() == before


@pytest.mark.parametrize("backend", ["double", "reference"])
def test_a_state_of_another_configuration_is_refused(backend):
    c = preset("paper-adaptive")
    other = preset("paper-adaptive")
    other.stages.b.adaptation.epsilon = 2e-3
    make_obj = (lambda cfg: Cascade(cfg)) if backend == "double" else ReferenceCascade
    a, b = make_obj(c), make_obj(other)
    a.process(Y)
    before = b.get_state()
    with pytest.raises(ValueError, match=r"^state\.config: "):
        b.set_state(a.get_state())
    assert b.get_state() == before


def test_the_bank_uses_the_scalar_cascades_fingerprint():
    c = preset("paper-adaptive")
    bank = Bank(c, 3)
    states = bank.get_state()
    assert {s["config"] for s in states} == {Cascade(c).get_state()["config"]}
    states[1] = Cascade(c, np.float32).get_state()
    states[1]["steps"] = states[0]["steps"]
    with pytest.raises(ValueError, match=r"state\.config"):
        bank.set_state(states)


@pytest.mark.parametrize("method", METHODS)
def test_baseline_states_carry_the_fingerprint_in_both_backends(method):
    c = default_config(method, 0.01)
    cpp, ref, flt = make(c), make(c, backend="reference"), make(c, dtype=np.float32)
    for o in (cpp, ref, flt):
        o.process(Y)
    assert cpp.get_state()["config"] == ref.get_state()["config"] != flt.get_state()["config"]
    ref.set_state(cpp.get_state())
    cpp.set_state(ref.get_state())
    other = METHODS[(METHODS.index(method) + 1) % len(METHODS)]
    alien = make(default_config(other, 0.01))
    for o in (cpp, ref):
        s = o.get_state()
        s["config"] = alien.get_state()["config"]
        with pytest.raises(ValueError, match=r"state\.config"):
            o.set_state(s)


def _bad_states(good):
    def with_(path, value):
        s = copy.deepcopy(good)
        d = s
        for k in path[:-1]:
            d = d[k]
        if value is KeyError:
            del d[path[-1]]
        else:
            d[path[-1]] = value
        return s
    return [
        ("steps", with_(["steps"], 2 ** 64)),
        ("steps", with_(["steps"], 1.5)),
        ("seeded", with_(["seeded"], "no")),
        ("a.hp", with_(["a", "hp"], None)),
        ("a.r", with_(["a", "r"], -1.0)),
        ("config", with_(["config"], KeyError)),
        ("config", with_(["config"], "xyz")),
        ("config", with_(["config"], 12345)),
    ]


@pytest.mark.parametrize("backend", ["double", "float", "reference"])
def test_malformed_states_are_refused_naming_the_key(backend):
    c, o = _objects("paper-adaptive")
    obj = o[backend]
    good = obj.get_state()
    for key, bad in _bad_states(good):
        with pytest.raises(ValueError) as exc:
            obj.set_state(bad)
        assert key.split(".")[-1] in str(exc.value), (key, str(exc.value))
        assert obj.get_state() == good
