"""The learning backends' seam (agents/backends.py): the table's rows name theirs, and what
differs between PyTorch and JAX is asked of the backend object."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import pytest

from agents.algorithms import ALGORITHMS, backend_of, torch_twin, twin_on
from agents.backends import BACKENDS, JAX, TORCH
from agents.policy import zip_backend

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_every_row_holds_a_backend_and_its_twin_is_mutual(name):
    row = ALGORITHMS[name]
    assert row.backend in BACKENDS.values() and row.extra == row.backend.extra
    if row.twin is not None:
        other = ALGORITHMS[row.twin]
        assert other.twin == name and other.backend is not row.backend
        assert other.class_name == row.class_name
        assert twin_on(name, other.backend) == row.twin
    assert twin_on(name, row.backend) == name


def test_torch_twin_refuses_what_is_not_a_jax_learner():
    with pytest.raises(ValueError, match="ppo is not a JAX learner with a PyTorch twin"):
        torch_twin("ppo", {})
    with pytest.raises(ValueError, match="sac is not a JAX learner"):
        torch_twin("sac", {})


@pytest.mark.jax  # imports flax: runs last (tests/conftest.py)
def test_each_backend_reads_an_activation_its_own_way():
    import flax.linen
    from torch import nn

    for name in ("nn.Tanh", "Tanh", "tanh", "torch.nn.Tanh"):
        assert TORCH.activation(name) is nn.Tanh
        assert JAX.activation(name) is flax.linen.tanh
    assert TORCH.activation(nn.GELU) is nn.GELU and JAX.activation(nn.GELU) is flax.linen.gelu
    with pytest.raises(ValueError, match="has no JAX"):
        JAX.activation("nn.Softmin")
    with pytest.raises(ValueError, match="is unknown"):
        TORCH.activation("swish")


def test_a_zip_is_told_apart_by_its_entries_without_unpickling(tmp_path):
    assert zip_backend(ROOT / "models" / "ppo" / "model.zip") is TORCH
    assert zip_backend(ROOT / "models" / "sac_jax" / "model.zip") is JAX
    assert zip_backend(ROOT / "README.md") is None
    forged = tmp_path / "forged.zip"  # torch's weights file, but an sbx policy in data
    with zipfile.ZipFile(forged, "w") as zf:
        zf.writestr("data", json.dumps({"policy": {":type:": "<class 'sbx.sac.policies'>"}}))
        zf.writestr("policy.pth", b"")
    assert zip_backend(forged) is JAX


@pytest.mark.parametrize(("backend", "device", "ok"), [
    (TORCH, "cpu", True), (TORCH, "tpu", False), (TORCH, "not a device", False),
    (JAX, "cpu", True), (JAX, "auto", True), (JAX, "cuda", False)])
def test_a_device_is_checked_by_the_backend_that_runs_it(backend, device, ok):
    assert (backend.check_device(device) is None) == ok


def test_versions_name_each_backends_libraries():
    assert set(TORCH.versions()) == {"torch", "stable_baselines3", "sb3_contrib"}
    jax = JAX.versions()
    assert {"sbx", "jax", "flax", "optax"} <= set(jax) and all(jax.values())
    assert backend_of("crossq_jax") is JAX and backend_of("crossq") is TORCH
