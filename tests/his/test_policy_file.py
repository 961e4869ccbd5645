"""Policy files: save → load rebuilds the same policy; bad files give one-line errors."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

import his.policy_file as policy_file
from his.learning_config import KTDConfig
from his.learnt import LearntPolicy, make_learnt_policy
from his.policy_file import (
    FORMAT_VERSION,
    IncompatiblePolicyError,
    PolicyFileError,
    load_policy,
)
from his.summary import SUMMARY_ACTIONS, SUMMARY_SIGNATURE, SummaryState


def random_state(rng: np.random.Generator) -> SummaryState:
    b_top = float(rng.random())
    return SummaryState(
        b_top, float(rng.random() * (1.0 - b_top)),
        str(rng.choice(["none", "inform", "affirm", "negate", "request"])),
        str(rng.choice(["none", "unique", "non-unique"])),
        str(rng.choice(["none", "informed", "grounded", "requested"])),
        str(rng.choice(["none", "consistent", "divergent"])),
    )


def random_admissible(rng: np.random.Generator) -> tuple[str, ...]:
    size = int(rng.integers(1, len(SUMMARY_ACTIONS) + 1))
    return tuple(rng.choice(SUMMARY_ACTIONS, size=size, replace=False))


@pytest.fixture(scope="module")
def trained() -> LearntPolicy:
    rng = np.random.default_rng(0)
    policy = LearntPolicy(belief_aware=True, config=KTDConfig(gamma=0.97),
                          rng=np.random.default_rng(1))
    for _ in range(40):
        policy.begin_dialogue()
        for _ in range(int(rng.integers(1, 6))):
            policy.act(random_state(rng), random_admissible(rng))
            policy.observe(-1.0)
        policy.observe(20.0 * float(rng.random() < 0.5), done=True)
    return policy


@pytest.fixture
def saved(trained: LearntPolicy, tmp_path: Path) -> Path:
    return trained.save(tmp_path / "policy.npz")


def error_of(path: Path, **kwargs: object) -> str:
    with pytest.raises(PolicyFileError) as info:
        LearntPolicy.load(path, **kwargs)  # type: ignore[arg-type]
    message = str(info.value)
    assert "\n" not in message
    assert str(path) in message
    return message


def test_save_then_load_gives_identical_decisions(trained: LearntPolicy, saved: Path) -> None:
    loaded = LearntPolicy.load(saved, rng=np.random.default_rng(9))
    assert (loaded.name, loaded.belief_aware, loaded.training) == ("ba-learnt", True, False)
    assert loaded.config == trained.config
    assert loaded.stats == trained.stats
    np.testing.assert_array_equal(loaded.ktd.mean, trained.ktd.mean)
    np.testing.assert_array_equal(loaded.ktd.covariance, trained.ktd.covariance)
    trained.training = False
    try:
        rng = np.random.default_rng(2)
        for _ in range(300):
            state, admissible = random_state(rng), random_admissible(rng)
            assert loaded.act(state, admissible) == trained.act(state, admissible)
    finally:
        trained.training = True


def test_a_loaded_policy_can_resume_training(saved: Path) -> None:
    policy = LearntPolicy.load(saved, rng=np.random.default_rng(0), training=True)
    before = policy.stats["updates"]
    policy.act(random_state(np.random.default_rng(0)), ("bye",))
    policy.observe(-1.0, done=True)
    assert policy.stats["updates"] == before + 1


def test_the_registry_factory_loads_a_file(saved: Path) -> None:
    policy = make_learnt_policy("ba-learnt", path=saved, rng=np.random.default_rng(0))
    assert policy.belief_aware and not policy.training
    message = str(pytest.raises(PolicyFileError, make_learnt_policy, "learnt", path=saved).value)
    assert "'ba-learnt' policy, 'learnt' was asked" in message


def test_the_header_is_versioned_json(saved: Path) -> None:
    with np.load(saved, allow_pickle=False) as archive:
        header = json.loads(archive["header"].tobytes())
    assert header["format"] == "bahis-policy" and header["version"] == FORMAT_VERSION
    assert header["policy"] == "ba-learnt"
    assert header["summary_signature"]["actions"] == list(SUMMARY_ACTIONS)
    assert header["config"]["gamma"] == 0.97


def test_missing_and_empty_files(tmp_path: Path) -> None:
    assert "no such policy file" in error_of(tmp_path / "absent.npz")
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    assert "not a bahis policy file (empty)" in error_of(empty)


def test_truncated_file(saved: Path) -> None:
    data = saved.read_bytes()
    for cut in (10, len(data) // 2, len(data) - 20):
        saved.write_bytes(data[:cut])
        assert "truncated or corrupt" in error_of(saved)


def test_corrupt_weights(saved: Path) -> None:
    data = bytearray(saved.read_bytes())
    middle = len(data) // 2  # inside the covariance
    data[middle : middle + 8] = b"\xff" * 8
    saved.write_bytes(bytes(data))
    assert "corrupt" in error_of(saved)


def test_foreign_files(tmp_path: Path) -> None:
    text = tmp_path / "notes.npz"
    text.write_text("not a policy at all\n")
    assert "not an .npz archive" in error_of(text)
    npy = tmp_path / "array.npz"
    with open(npy, "wb") as handle:
        np.save(handle, np.zeros(3))
    assert "not an .npz archive" in error_of(npy)
    other = tmp_path / "other.npz"
    np.savez(other, weights=np.zeros(3))
    assert "without a bahis header" in error_of(other)
    header = np.frombuffer(json.dumps({"format": "gym-policy"}).encode(), np.uint8)
    np.savez(other, header=header, mean=np.zeros(1), covariance=np.eye(1))
    assert "format 'gym-policy'" in error_of(other)


def rewrite_header(path: Path, **changes: object) -> None:
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    header = json.loads(arrays["header"].tobytes())
    header.update(changes)
    arrays["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)
    np.savez(path, **arrays)


def test_a_newer_format_version_is_refused(saved: Path) -> None:
    rewrite_header(saved, version=FORMAT_VERSION + 1)
    assert "newer bahis" in error_of(saved)


def test_a_header_that_lies_about_the_weights_is_corrupt(saved: Path) -> None:
    rewrite_header(saved, dimension=3)
    assert "corrupt policy file (header declares 3 weights, its summary space has" \
        in error_of(saved)


def npy_header(shape: tuple[int, ...]) -> bytes:
    """The .npy header of a float64 array of ``shape`` (the data itself left out)."""
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buffer, {"descr": "<f8", "fortran_order": False, "shape": shape})
    return buffer.getvalue()


def test_a_crafted_archive_asking_for_gigabytes_is_refused_before_allocating(
    saved: Path, tmp_path: Path
) -> None:
    """A 7 MB archive whose weights declare 29,000² float64 (6.7 GiB): refused from the
    declared shapes, without allocating them (a MemoryError or a swap storm otherwise)."""
    with np.load(saved, allow_pickle=False) as archive:
        header = json.loads(archive["header"].tobytes())
    bomb = tmp_path / "bomb.npz"
    n, honest = 29_000, header["dimension"]
    messages = []
    for dimension in (n, honest):  # a lying header, then an honest one with a lying member
        header["dimension"] = dimension
        with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive:
            archive.writestr("header.npy", npy_bytes(
                np.frombuffer(json.dumps(header).encode(), np.uint8)))
            archive.writestr("mean.npy", npy_bytes(np.zeros(dimension)))
            archive.writestr("covariance.npy", npy_header((n, n)) + bytes(7 << 20))
        assert bomb.stat().st_size < 8 << 20
        messages.append(error_of(bomb))
    assert f"corrupt policy file (header declares {n} weights, its summary space has " \
        f"{honest})" in messages[0]
    assert f"corrupt policy file (covariance declared as <f8 ({n}, {n}), expected <f8 " \
        f"({honest}, {honest}))" in messages[1]


def npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


def test_a_saved_policy_gets_the_usual_permissions(trained: LearntPolicy, tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        path = trained.save(tmp_path / "p.npz")
        os.umask(0o027)
        other = trained.save(tmp_path / "q.npz")
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644
    assert other.stat().st_mode & 0o777 == 0o640


def test_a_killed_writers_temporary_file_is_removed_by_the_next_save(
    trained: LearntPolicy, saved: Path
) -> None:
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"],
                          capture_output=True, text=True, check=True).stdout.strip()
    stale = saved.parent / f".{saved.name}.{dead}-0badc0de.tmp"
    stale.write_bytes(b"PK\x03\x04 half a zip")
    live = saved.parent / f".{saved.name}.{os.getpid()}-0badc0de.tmp"  # a writer still at it
    live.write_bytes(b"PK")
    trained.save(saved)
    assert sorted(os.listdir(saved.parent)) == sorted([saved.name, live.name])


def test_another_summary_space_is_refused_with_both_named(tmp_path: Path) -> None:
    other = dict(SUMMARY_SIGNATURE)
    other["actions"] = tuple(a for a in SUMMARY_ACTIONS if a != "inform-divergent-belief")
    path = LearntPolicy(signature=other).save(tmp_path / "old.npz")
    with pytest.raises(IncompatiblePolicyError) as info:
        LearntPolicy.load(path)
    message = str(info.value)
    assert "\n" not in message
    assert "trained on summary space v1 [b_top/b_second; last_user_actx16; " in message
    assert "; 10 actions] #" in message
    assert "this dialogue manager uses v1 [b_top/b_second; " in message
    assert "; 11 actions] #" in message
    assert "(actions: the file lacks ['inform-divergent-belief']); retrain" in message
    assert LearntPolicy.load(path, signature=other).features.dimension == 10 * 52


def test_another_policy_kind_is_refused(saved: Path) -> None:
    assert "'ba-learnt' policy, 'learnt' was asked" in error_of(saved, belief_aware=False)
    rewrite_header(saved, policy="hdc")
    assert "holds a 'hdc' policy" in error_of(saved)


def test_a_failed_save_leaves_the_previous_file_and_no_temporary(
    trained: LearntPolicy, saved: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    good = saved.read_bytes()

    def crash(handle: object, **arrays: np.ndarray) -> None:
        handle.write(b"PK\x03\x04 half a zip")  # type: ignore[attr-defined]
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(policy_file, "_write_archive", crash)
    with pytest.raises(PolicyFileError, match="cannot write \\(No space left on device\\)"):
        trained.save(saved)
    assert saved.read_bytes() == good
    assert os.listdir(saved.parent) == [saved.name]

    def interrupted(handle: object, **arrays: np.ndarray) -> None:
        handle.write(b"PK\x03\x04")  # type: ignore[attr-defined]
        raise KeyboardInterrupt

    monkeypatch.setattr(policy_file, "_write_archive", interrupted)
    with pytest.raises(KeyboardInterrupt):
        trained.save(saved)
    assert saved.read_bytes() == good
    assert os.listdir(saved.parent) == [saved.name]
    assert load_policy(saved).policy == "ba-learnt"


def test_saving_into_a_missing_directory(trained: LearntPolicy, tmp_path: Path) -> None:
    with pytest.raises(PolicyFileError, match="cannot write"):
        trained.save(tmp_path / "nowhere" / "policy.npz")


def test_a_fresh_save_creates_the_file_and_overwrites_atomically(
    trained: LearntPolicy, tmp_path: Path
) -> None:
    path = tmp_path / "p.npz"
    trained.save(path)
    first = path.read_bytes()
    trained.save(path)
    assert path.read_bytes() == first  # same policy, same bytes
    assert sorted(os.listdir(tmp_path)) == ["p.npz"]
