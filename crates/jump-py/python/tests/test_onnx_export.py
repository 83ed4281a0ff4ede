"""``jumpctl export`` writes a policy as an ONNX model whose actions, run by onnxruntime, equal the
Rust policy's (``sac::Policy::act``, through the reference binary) on the same observations:
observations recorded from jump episodes driven by the exported model, and wider random ones
(so that the normalizer's clip is reached)."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from a1jump import JumpEnv

try:
    import onnxruntime as ort
except ImportError as e:  # pragma: no cover - depends on the machine
    pytest.skip(
        f"onnxruntime not installed ({e}); scripts/python-tests.sh installs it unless the "
        "install failed",
        allow_module_level=True,
    )

REPO = Path(__file__).resolve().parents[4]
COMMITTED = REPO / "assets" / "policies" / "blocks-10cm-high.sacp"
# Max |ONNX action - Rust action|. Both sides compute in float32 and neither exactly: the Rust
# policy's tanh is a rational approximation (abs error < 5e-7 per unit) and its products sum in
# faer's order, onnxruntime uses its own tanh and order. Through the committed policy's two
# 256-wide layers this leaves each side a few 1e-6 from the float64 result (the Rust side 2.7e-6
# at most on 200 random observations), so its tolerance is twice that of the small networks.
TOLERANCE = 1e-5
TOLERANCE_WIDE = 2e-5


@pytest.fixture(scope="module")
def jumpctl() -> Path:
    env = os.environ.get("A1JUMP_JUMPCTL_BIN")
    binary = Path(env) if env else REPO / "target" / "debug" / "jumpctl"
    if not binary.is_file():
        pytest.fail(
            f"the jumpctl binary {binary} is missing: build it with `cargo build -p cli` "
            "(scripts/python-tests.sh does) or set A1JUMP_JUMPCTL_BIN"
        )
    return binary


def _export(jumpctl: Path, source: list[str], out: Path) -> ort.InferenceSession:
    subprocess.run([str(jumpctl), "export", *source, "--out", str(out)], check=True)
    return ort.InferenceSession(str(out), providers=["CPUExecutionProvider"])


def _onnx_actions(session: ort.InferenceSession, obs: np.ndarray) -> np.ndarray:
    return session.run(["action"], {"obs": obs.astype(np.float32)})[0]


def _rust_actions(rust_reference, policy: Path, obs: np.ndarray) -> np.ndarray:
    # The float32 values the model sees, so both sides get the same observations.
    rows = obs.astype(np.float32).astype(np.float64).tolist()
    out = rust_reference("policy-act", {"policy": str(policy), "observations": rows})
    return np.asarray(out["actions"], dtype=np.float64)


def _recorded_observations(session: ort.InferenceSession, episodes: int) -> np.ndarray:
    """Observations of jump episodes on the 10 cm blocks, each action the exported model's."""
    env = JumpEnv(noise="blocks-10cm", trajectories=REPO / "assets" / "trajectories")
    rows = []
    for seed in range(episodes):
        obs, _ = env.reset(seed=seed)
        done = False
        while not done:
            rows.append(obs)
            action = _onnx_actions(session, obs[None, :])[0]
            obs, _, terminated, truncated, _ = env.step(action.astype(np.float64))
            done = terminated or truncated
    return np.asarray(rows)


def test_committed_policy_matches_rust_on_recorded_observations(jumpctl, rust_reference, tmp_path):
    session = _export(jumpctl, ["--policy", str(COMMITTED)], tmp_path / "policy.onnx")
    assert [(i.name, i.shape) for i in session.get_inputs()] == [("obs", ["N", 780])]
    assert [(o.name, o.shape) for o in session.get_outputs()] == [("action", ["N", 12])]
    meta = session.get_modelmeta()
    assert meta.producer_name == "jumpctl"
    props = meta.custom_metadata_map
    assert props["obs_dim"] == "780" and props["act_dim"] == "12"
    assert props["normalized"] == "false" and props["source"] == str(COMMITTED)
    assert len(props["source_checksum"]) == 16

    recorded = _recorded_observations(session, episodes=2)
    assert recorded.shape[1] == 780 and len(recorded) > 20
    rng = np.random.default_rng(0)
    perturbed = recorded + rng.normal(scale=0.5, size=recorded.shape)
    obs = np.concatenate([recorded, perturbed])
    got = _onnx_actions(session, obs)  # the whole batch in one run
    want = _rust_actions(rust_reference, COMMITTED, obs)
    diff = np.abs(got - want).max()
    print(f"committed policy: {len(obs)} observations, max |ONNX - Rust| = {diff:.3g}")
    assert got.shape == want.shape == (len(obs), 12)
    assert np.all(np.abs(got) <= 1.0)
    assert diff <= TOLERANCE_WIDE
    assert np.median(np.abs(got - want)) <= 1e-6
    # Batch rows are independent: one row alone gives the same action.
    np.testing.assert_allclose(_onnx_actions(session, obs[:1]), got[:1], rtol=0, atol=1e-6)


@pytest.mark.parametrize(
    "activation,normalized", [("tanh", True), ("relu", True), ("tanh", False), ("relu", False)]
)
def test_random_policy_matches_rust(jumpctl, rust_reference, tmp_path, activation, normalized):
    obs_dim, act_dim = 11, 4
    rng = np.random.default_rng(1)
    mean = rng.uniform(-2.0, 2.0, size=obs_dim)
    std = rng.uniform(0.1, 3.0, size=obs_dim)
    stats = mean + std * rng.normal(size=(200, obs_dim))
    run = tmp_path / "run"
    run.mkdir()
    policy = run / "policy.sacp"
    rust_reference(
        "random-policy",
        {
            "path": str(policy),
            "sizes": [obs_dim, 32, 32, 2 * act_dim],
            "activation": activation,
            "seed": 7,
            "normalizer": {"clip": 2.0, "observations": stats.tolist()} if normalized else None,
        },
    )
    session = _export(jumpctl, ["--run", str(run)], tmp_path / "policy.onnx")
    expected = "true" if normalized else "false"
    assert session.get_modelmeta().custom_metadata_map["normalized"] == expected
    # Four standard deviations: many components beyond the clip of 2.
    obs = mean + 4.0 * std * rng.normal(size=(300, obs_dim))
    got = _onnx_actions(session, obs)
    want = _rust_actions(rust_reference, policy, obs)
    diff = np.abs(got - want).max()
    print(f"{activation} normalized={normalized}: max |ONNX - Rust| = {diff:.3g}")
    assert got.shape == (300, act_dim)
    assert diff <= TOLERANCE
