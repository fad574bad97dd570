"""Demonstrations: collection, motion segments, files (round trip and clear errors), Minari."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

import lfd_gym  # noqa: F401
from lfd_gym.demos import SCHEMA_VERSION, DemoFileError, DemoSet, collect


@pytest.fixture(scope="module")
def supported() -> DemoSet:
    return collect("lfd_gym/SitUp-v0", 4, seed=7, supported=True)


def test_collect_records_traces_actions_and_success(supported):
    assert len(supported) == 4 and supported.successes.all()
    assert supported.sensor_names[0] == "left_arm_force_x"
    for d in supported:
        assert d.full_trace.shape == (1 + 20 + 2 * 120, 11)
        assert d.step_lengths.tolist() == [1, 140, 120]
        assert d.actions.tolist() == [2, 2]
        assert d.observations.shape == (3, 60)
        assert d.teacher is not None


def test_motion_segment_spans_teacher_onset_to_sitting(supported):
    for d in supported:
        start, stop = d.segment
        onset = round(d.teacher["onset"] / supported.sensor_dt)
        assert start == max(0, onset - 20)  # 0.1 s before the lift
        assert stop < len(d.full_trace)  # sitting reached before the end, plus 0.1 s
        hips = d.full_trace[stop - 21, 4:6]
        assert (hips >= np.radians(70)).all()  # the sitting posture 0.1 s before the stop
        np.testing.assert_array_equal(d.sensor_trace, d.full_trace[start:stop])


def test_collect_is_reproducible_and_seeds_differ(supported):
    again = collect("lfd_gym/SitUp-v0", 4, seed=7, supported=True)
    for a, b in zip(supported, again, strict=True):
        np.testing.assert_array_equal(a.full_trace, b.full_trace)
    assert len({d.seed for d in supported}) == 4


def test_open_loop_policy_and_bad_arguments():
    ds = collect("lfd_gym/SitUp-v0", 1, seed=0, policy=[1, 1])
    assert ds[0].success and ds[0].segment[0] == 0
    with pytest.raises(ValueError, match="n_episodes"):
        collect("lfd_gym/SitUp-v0", 0, seed=0)
    with pytest.raises(ValueError, match="policy"):
        collect("lfd_gym/SitUp-v0", 1, seed=0, policy=[1])


def test_save_load_round_trip(tmp_path, supported):
    path = tmp_path / "demos.npz"
    supported.save(path)
    loaded = DemoSet.load(path)
    assert loaded.env_id == supported.env_id and loaded.env_kwargs == {"supported": True}
    assert loaded.sensor_names == supported.sensor_names
    for a, b in zip(supported, loaded, strict=True):
        np.testing.assert_array_equal(a.full_trace, b.full_trace)
        np.testing.assert_array_equal(a.actions, b.actions)
        assert a.segment == b.segment and a.success == b.success and a.teacher == b.teacher


def test_truncated_file_raises_clear_error(tmp_path, supported):
    path = tmp_path / "demos.npz"
    supported.save(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DemoFileError, match="corrupt or truncated"):
        DemoSet.load(path)


def test_garbage_and_missing_files(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip file at all")
    with pytest.raises(DemoFileError, match="corrupt or truncated"):
        DemoSet.load(bad)
    with pytest.raises(FileNotFoundError, match="does not exist"):
        DemoSet.load(tmp_path / "nope.npz")


def _rewrite(path, out, edit):
    with np.load(path) as z:
        files = {k: z[k] for k in z.files}
    edit(files)
    np.savez(out, **files)


def test_wrong_schema_version_raises(tmp_path, supported):
    path = tmp_path / "demos.npz"
    supported.save(path)

    def bump(files):
        meta = json.loads(str(files["metadata"]))
        meta["schema_version"] = SCHEMA_VERSION + 1
        files["metadata"] = np.array(json.dumps(meta))

    _rewrite(path, tmp_path / "v2.npz", bump)
    with pytest.raises(DemoFileError, match="schema version"):
        DemoSet.load(tmp_path / "v2.npz")


def test_inconsistent_arrays_raise(tmp_path, supported):
    path = tmp_path / "demos.npz"
    supported.save(path)

    def chop(files):
        files["demo1/full_trace"] = files["demo1/full_trace"][:, :5]

    _rewrite(path, tmp_path / "chopped.npz", chop)
    with pytest.raises(DemoFileError, match="demo 1 is inconsistent"):
        DemoSet.load(tmp_path / "chopped.npz")

    def drop(files):
        del files["demo0/actions"]

    _rewrite(path, tmp_path / "dropped.npz", drop)
    with pytest.raises(DemoFileError, match="lacks the arrays"):
        DemoSet.load(tmp_path / "dropped.npz")
    with zipfile.ZipFile(tmp_path / "nometa.npz", "w") as z:
        z.writestr("x.npy", b"")
    with pytest.raises(DemoFileError):
        DemoSet.load(tmp_path / "nometa.npz")


def test_minari_round_trip_offline(tmp_path, monkeypatch, supported):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    dataset = supported.to_minari("lfd_gym/situp/supported-v0")
    assert dataset.total_episodes == 4
    for ep, demo in zip(dataset.iterate_episodes(), supported, strict=True):
        lengths = np.asarray(ep.infos["sensor_trace_len"])
        np.testing.assert_array_equal(lengths, demo.step_lengths)
        for step, n in zip(ep.infos["sensor_trace"], lengths, strict=True):
            assert (step[n:] == 0.0).all()  # zero-padded as the envs pad, not NaN
    back = DemoSet.from_minari("lfd_gym/situp/supported-v0")
    assert back.env_kwargs == {"supported": True}
    for a, b in zip(supported, back, strict=True):
        np.testing.assert_array_equal(a.full_trace, b.full_trace)
        np.testing.assert_array_equal(a.observations, b.observations)
        assert a.segment == b.segment and a.success == b.success
