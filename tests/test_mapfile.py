"""The map file: round trip, atomic write, clear errors for bad files, load time."""

from __future__ import annotations

import io
import json
import math
import os
import time
import zipfile
from pathlib import Path

import cv2
import numpy as np
import pytest

from vtm_bt.errors import InputError
from vtm_bt.geometry import Pose
from vtm_bt.mapping import mapfile
from vtm_bt.mapping.mapfile import MAP_FORMAT, MAP_VERSION, load_map, map_summary, save_map
from vtm_bt.mapping.model import Location, TaughtMap
from vtm_bt.vision.detection import Detection
from vtm_bt.vision.model import FeatureConfig, ObjectModel, ViewFeatures


def make_map(models: int = 4, keypoints: int = 30, width: int = 128, dtype: type = np.float32,
             locations: int = 3, seed: int = 0, world: str = "worlds/lounge.yaml") -> TaughtMap:
    rng = np.random.default_rng(seed)
    bank = []
    for i in range(models):
        n = 0 if i == 1 else keypoints + i % 7      # one model without keypoints
        desc = (rng.random((n, width), dtype=np.float32) if dtype == np.float32
                else rng.integers(0, 256, (n, width), dtype=np.uint8))
        bank.append(ObjectModel(id=i, keypoints=rng.random((n, 2), dtype=np.float32) * 640,
                                descriptors=desc, image_size=(640, 480),
                                pose=Pose(0.25 * i, 1.0, 0.1 * i - 0.2),
                                camera_yaw=-0.5 + 0.25 * i))
    locs = []
    for j in range(locations):
        dets = {m: Detection(model=m, matches=7 + m, centroid=(100.5 + m, 200.25),
                             body_x=0.3 * m - 0.4, body_y=-0.05 * j, cov_x=130.0 + 1000 * m,
                             cov_y=44000.0 / (m + 1), cov_xy=-12.5 * m,
                             box=(1.0, 2.0, 300.0, 400.0),
                             views=1 + j, time=12.5 * j, camera="top" if m % 2 else "bottom")
                for m in range(models) if (m + j) % 3 != 0}
        views = tuple(ViewFeatures(
            "top" if v else "bottom", math.radians(30.0 * v - 30.0), math.radians(-10.0 * j),
            rng.random((5 * v + j, 2), dtype=np.float32) * 640,
            rng.random((5 * v + j, width), dtype=np.float32) if dtype == np.float32
            else rng.integers(0, 256, (5 * v + j, width), dtype=np.uint8)) for v in range(3))
        locs.append(Location(index=j, pose=Pose(1.0 + 0.25 * j, 2.0, math.radians(170 - 90 * j)),
                             is_target=j == locations - 1, detections=dets,
                             view=math.radians(160 - 90 * j), views=views))
    return TaughtMap(world=world, path="kitchen", embodiment="nao",
                     features=FeatureConfig("kaze", {"nOctaves": 3, "threshold": 0.002,
                                                     "upright": False, "scale": 0.5}),
                     models=tuple(bank), locations=tuple(locs), min_matches=7)


def assert_same(a: TaughtMap, b: TaughtMap) -> None:
    assert (a.world, a.path, a.embodiment, a.features, a.min_matches) == (
        b.world, b.path, b.embodiment, b.features, b.min_matches)
    assert len(a.models) == len(b.models)
    for ma, mb in zip(a.models, b.models, strict=True):
        assert (ma.id, ma.image_size) == (mb.id, mb.image_size)
        assert ma.camera_yaw == pytest.approx(mb.camera_yaw, abs=1e-12)
        assert ma.pose.as_array() == pytest.approx(mb.pose.as_array(), abs=1e-12)
        assert ma.keypoints.dtype == mb.keypoints.dtype == np.float32
        assert ma.descriptors.dtype == mb.descriptors.dtype
        np.testing.assert_array_equal(ma.keypoints, mb.keypoints)
        np.testing.assert_array_equal(ma.descriptors, mb.descriptors)
    assert len(a.locations) == len(b.locations)
    for la, lb in zip(a.locations, b.locations, strict=True):
        assert (la.index, la.is_target) == (lb.index, lb.is_target)
        assert la.pose.as_array() == pytest.approx(lb.pose.as_array(), abs=1e-12)
        assert la.view_heading == pytest.approx(lb.view_heading, abs=1e-12)
        assert list(la.detections) == list(lb.detections)
        for da, db in zip(la.detections.values(), lb.detections.values(), strict=True):
            assert (da.body_x, da.body_y) == pytest.approx((db.body_x, db.body_y), abs=1e-12)
            same_angles = {"body_x": db.body_x, "body_y": db.body_y}
            assert da.__class__(**{**da.__dict__, **same_angles}) == db
        assert len(la.views) == len(lb.views)
        for va, vb in zip(la.views, lb.views, strict=True):
            assert va.camera == vb.camera
            assert (va.yaw, va.pitch) == pytest.approx((vb.yaw, vb.pitch), abs=1e-12)
            np.testing.assert_array_equal(va.keypoints, vb.keypoints)
            np.testing.assert_array_equal(va.descriptors, vb.descriptors)
            assert va.descriptors.dtype == vb.descriptors.dtype


@pytest.mark.parametrize("dtype,width", [(np.float32, 128), (np.uint8, 32)])
def test_round_trip(tmp_path: Path, dtype: type, width: int) -> None:
    taught = make_map(dtype=dtype, width=width)
    save_map(taught, tmp_path / "m.vtm")
    loaded = load_map(tmp_path / "m.vtm")
    assert_same(taught, loaded)
    assert loaded.models[1].keypoints.shape == (0, 2)
    assert loaded.models[1].descriptors.shape == (0, width)
    assert loaded.locations[0].views[0].keypoints.shape == (0, 2)  # 5 * 0 + 0 keypoints
    assert all(d.keypoints is None for loc in loaded.locations for d in loc.detections.values())
    assert os.listdir(tmp_path) == ["m.vtm"]


def test_views_are_memory_mapped_and_outlive_a_new_save(tmp_path: Path) -> None:
    """The taught views are mapped from the file, not read (only the baselines use them); a
    save renames a new file over the old one, so a map loaded before keeps its views."""
    path = tmp_path / "m.vtm"
    taught = make_map(dtype=np.uint8, width=32)
    save_map(taught, path)
    loaded = load_map(path)
    view = loaded.locations[2].views[1]
    assert isinstance(view.descriptors, np.memmap) and isinstance(view.keypoints, np.memmap)
    assert not view.descriptors.flags.writeable
    assert not isinstance(loaded.models[0].descriptors, np.memmap)  # the models are read
    save_map(make_map(dtype=np.uint8, width=32, seed=1), path)
    assert_same(taught, loaded)


def test_a_compressed_map_is_read_not_mapped(tmp_path: Path) -> None:
    path = tmp_path / "m.vtm"
    taught = make_map(dtype=np.uint8, width=32)
    save_map(taught, path)
    with np.load(path, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    with open(path, "wb") as f:
        np.savez_compressed(f, **content)
    loaded = load_map(path)
    assert not isinstance(loaded.locations[2].views[1].descriptors, np.memmap)
    assert_same(taught, loaded)


def test_round_trip_of_an_empty_map(tmp_path: Path) -> None:
    taught = make_map(models=0, locations=0)
    save_map(taught, tmp_path / "e.vtm")
    loaded = load_map(str(tmp_path / "e.vtm"))
    assert (loaded.models, loaded.locations) == ((), ())


def test_summary() -> None:
    s = map_summary(make_map())
    # Location j stores the models m in 0..3 with (m + j) % 3 != 0: 2, 3 and 3 detections.
    assert s == {"world": "worlds/lounge.yaml", "path": "kitchen", "embodiment": "nao",
                 "features": {"name": "kaze", "params": {"nOctaves": 3, "threshold": 0.002,
                                                         "upright": False, "scale": 0.5}},
                 "min_matches": 7, "models": 4, "keypoints": 30 + 32 + 33, "locations": 3,
                 "views": 9, "targets": 1, "places": 0,
                 "detections_per_location": {"min": 2, "mean": pytest.approx(8 / 3), "max": 3}}
    assert json.dumps(s)


def test_interrupted_rename_leaves_the_old_map(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    target = tmp_path / "m.vtm"
    old = make_map(world="old")
    save_map(old, target)

    def crash(src: str, dst: str) -> None:
        raise OSError("power cut")

    monkeypatch.setattr(mapfile.os, "replace", crash)
    with pytest.raises(OSError, match="power cut"):
        save_map(make_map(world="new", seed=1), target)
    monkeypatch.undo()
    assert os.listdir(tmp_path) == ["m.vtm"]
    assert_same(old, load_map(target))


def test_save_refuses_inconsistent_models(tmp_path: Path) -> None:
    taught = make_map()
    mixed = taught.models[:1] + (make_map(dtype=np.uint8, width=32).models[2],)
    bad = TaughtMap("w", "p", "nao", taught.features, mixed, ())
    with pytest.raises(ValueError, match="one dtype and width"):
        save_map(bad, tmp_path / "m.vtm")
    assert os.listdir(tmp_path) == []


def expect_error(path: Path, *fragments: str) -> InputError:
    with pytest.raises(InputError) as info:
        load_map(path)
    message = str(info.value)
    assert message.startswith(str(path))
    for fragment in fragments:
        assert fragment in message
    return info.value


def test_missing_file(tmp_path: Path) -> None:
    expect_error(tmp_path / "nope.vtm", "no such file")
    expect_error(tmp_path, "readable")                   # a folder


@pytest.mark.parametrize("keep", [0.5, 0.99])
def test_truncated_file(tmp_path: Path, keep: float) -> None:
    save_map(make_map(), tmp_path / "m.vtm")
    data = (tmp_path / "m.vtm").read_bytes()
    (tmp_path / "cut.vtm").write_bytes(data[:int(len(data) * keep)])
    expect_error(tmp_path / "cut.vtm", "truncated or damaged")


def test_foreign_files(tmp_path: Path) -> None:
    ok, png = cv2.imencode(".png", np.zeros((8, 8), np.uint8))
    (tmp_path / "a.png").write_bytes(png.tobytes())
    expect_error(tmp_path / "a.png", "something else")
    (tmp_path / "r.bin").write_bytes(np.random.default_rng(3).bytes(5000))
    expect_error(tmp_path / "r.bin", "something else")
    (tmp_path / "empty").write_bytes(b"")
    expect_error(tmp_path / "empty", "something else")
    with zipfile.ZipFile(tmp_path / "z.zip", "w") as z:
        z.writestr("hello.txt", "hi")
    expect_error(tmp_path / "z.zip", ":header:", "not a vtm-bt map")
    np.savez(tmp_path / "n.npz", a=np.arange(3))
    expect_error(tmp_path / "n.npz", ":header:", "not a vtm-bt map")


def rewrite(path: Path, edit_header=None, **arrays: np.ndarray) -> None:
    """Re-save a map file with its header edited and/or some arrays replaced."""
    with np.load(path, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    header = json.loads(content["header"].tobytes())
    if edit_header:
        edit_header(header)
    content["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)
    content.update(arrays)
    buffer = io.BytesIO()
    np.savez(buffer, **content)
    path.write_bytes(buffer.getvalue())


def as_version_4(path: Path) -> None:
    """Rewrite a map as version 4 wrote it: its detections listed in the header's locations."""
    with np.load(path, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    header = json.loads(content["header"].tobytes())
    offsets, ints, values = (content.pop(n) for n in ("detection_offsets", "detection_ints",
                                                     "detection_values"))
    cameras = header.pop("cameras")
    for i, entry in enumerate(header["locations"]):
        entry["detections"] = [
            {"model": int(ints[r, 0]), "matches": int(ints[r, 1]), "views": int(ints[r, 2]),
             "camera": cameras[ints[r, 3]], "centroid": values[r, 0:2].tolist(),
             "body_x": float(values[r, 2]), "body_y": float(values[r, 3]),
             "cov_x": float(values[r, 4]), "cov_y": float(values[r, 5]),
             "cov_xy": float(values[r, 6]), "box": values[r, 7:11].tolist(),
             "time": float(values[r, 11])} for r in range(offsets[i], offsets[i + 1])]
    header["version"] = 4
    content["header"] = np.frombuffer(json.dumps(header).encode(), np.uint8)
    with open(path, "wb") as f:
        np.savez(f, **content)


@pytest.fixture
def saved(tmp_path: Path) -> Path:
    save_map(make_map(), tmp_path / "m.vtm")
    return tmp_path / "m.vtm"


def test_newer_and_foreign_format(saved: Path) -> None:
    rewrite(saved, lambda h: h.update(version=MAP_VERSION + 1))
    expect_error(saved, ":header.version:", f"version {MAP_VERSION}", "newer vtm-bt")
    rewrite(saved, lambda h: h.update(version=1, format="other-map"))
    expect_error(saved, ":header.format:", MAP_FORMAT, "other-map")


def test_a_version_2_map_loads_without_views(saved: Path) -> None:
    def as_version_2(h: dict) -> None:
        h.update(version=2)
        for entry in h["locations"]:
            entry.pop("views")

    as_version_4(saved)
    rewrite(saved, as_version_2)
    loaded = load_map(saved)
    assert [loc.views for loc in loaded.locations] == [()] * 3
    assert loaded.locations[1].view_heading == pytest.approx(math.radians(70.0))


def test_a_version_1_map_was_taught_facing_the_pose_heading(saved: Path) -> None:
    def as_version_1(h: dict) -> None:
        h.update(version=1)
        for entry in h["locations"]:
            entry.pop("view")
            entry.pop("views")

    as_version_4(saved)
    rewrite(saved, as_version_1)
    loaded = load_map(saved)
    assert [loc.view for loc in loaded.locations] == [None] * 3
    assert [loc.steer_offset for loc in loaded.locations] == [0.0] * 3


def test_inconsistent_arrays(saved: Path) -> None:
    good = dict(np.load(saved, allow_pickle=False))
    rewrite(saved, offsets=np.array([0, 1, 2, 3, 999]))
    expect_error(saved, ":offsets:", "non-decreasing")
    rewrite(saved, offsets=good["offsets"][:-1])
    expect_error(saved, ":offsets:", "5 integers")
    rewrite(saved, offsets=good["offsets"], keypoints=good["keypoints"].astype(np.float64))
    expect_error(saved, ":keypoints:", "float32")
    rewrite(saved, keypoints=good["keypoints"], descriptors=good["descriptors"][:-1])
    expect_error(saved, ":descriptors:", "float32 or uint8")
    rewrite(saved, descriptors=np.array(["x"] * len(good["keypoints"])))
    expect_error(saved, ":descriptors:")


def test_inconsistent_view_arrays(saved: Path) -> None:
    good = dict(np.load(saved, allow_pickle=False))
    rewrite(saved, view_offsets=good["view_offsets"][:-1])
    expect_error(saved, ":view_offsets:", "10 integers", "views of all locations")
    rewrite(saved, view_offsets=good["view_offsets"],
            view_descriptors=good["view_descriptors"].astype(np.uint8))
    expect_error(saved, ":view_descriptors:", "like the models'", "float32, 128 wide")
    rewrite(saved, view_descriptors=good["view_descriptors"][:, :64])
    expect_error(saved, ":view_descriptors:", "128 wide")
    with open(saved, "wb") as f:
        np.savez(f, **{k: v for k, v in good.items() if k != "view_keypoints"})
    expect_error(saved, ":view_keypoints:", "missing")


def test_a_version_4_map_lists_its_detections_in_the_header_and_loads_the_same(
        saved: Path, tmp_path: Path) -> None:
    version_5 = load_map(saved)
    as_version_4(saved)
    version_4 = load_map(saved)
    assert version_4.locations == version_5.locations  # every Detection field, bit for bit
    assert [list(loc.detections) for loc in version_4.locations] == [[1, 2], [0, 1, 3], [0, 2, 3]]


def test_bad_detection_arrays(saved: Path) -> None:
    good = dict(np.load(saved, allow_pickle=False))
    ints, values = good["detection_ints"], good["detection_values"]
    # Location 1 stores models 0, 1 and 3: rows 2, 3 and 4 of the arrays.

    def changed(array: np.ndarray, row: int, column: int, value: float) -> np.ndarray:
        copy = array.copy()
        copy[row, column] = value
        return copy

    def expect(fragments: tuple[str, ...], **arrays: np.ndarray) -> None:
        rewrite(saved, **{**good, **arrays})
        expect_error(saved, *fragments)

    expect((":locations[1].detections[0].model:", "a model id in 0..3, found 99", "row 2"),
           detection_ints=changed(ints, 2, 0, 99))
    expect((":locations[1].detections[1].model:", "model 0 comes twice", "row 3"),
           detection_ints=changed(ints, 3, 0, 0))
    expect((":locations[1].detections[2].values:", "finite numbers", "nan"),
           detection_values=changed(values, 4, 9, np.nan))
    expect((":locations[2].detections[0].camera:", "the header's 2 cameras, found 2"),
           detection_ints=changed(ints, 5, 3, 2))
    expect((":locations[0].detections[1].matches:", "at least 0, found -1"),
           detection_ints=changed(ints, 1, 1, -1))
    expect((":detection_offsets:", "non-decreasing offsets from 0 to 8"),
           detection_offsets=np.array([0, 3, 2, 8]))
    expect((":detection_offsets:", "4 integers (one more than the locations)"),
           detection_offsets=good["detection_offsets"][:-1])
    expect((":detection_ints:", "(S, 4) integer array (model, matches, views, camera)"),
           detection_ints=ints[:, :3])
    expect((":detection_values:", "(8, 12) float64 array", "float32"),
           detection_values=values.astype(np.float32))
    with open(saved, "wb") as f:
        np.savez(f, **{k: v for k, v in good.items() if k != "detection_values"})
    expect_error(saved, ":detection_values:", "missing")
    rewrite(saved, lambda h: h.update(cameras=["top", 3]),
            **{k: v for k, v in good.items() if k != "header"})
    expect_error(saved, ":cameras:", "a list of camera names")


def test_bad_header_entries(saved: Path) -> None:
    as_version_4(saved)  # the detections' fields as JSON, checked one by one
    pristine = saved.read_bytes()

    def broken(edit) -> Path:
        saved.write_bytes(pristine)
        rewrite(saved, edit)
        return saved

    # Location 1 stores models 0, 1 and 3.
    def model(value: int):
        return lambda h: h["locations"][1]["detections"][0].update(model=value)

    expect_error(broken(model(99)), ":locations[1].detections[0].model:", "0..3", "99")
    expect_error(broken(model(1)), ":locations[1].detections[1].model:", "model 1 comes twice")
    expect_error(broken(lambda h: h["locations"][2].pop("pose")), ":locations[2].pose:",
                 "missing")

    # every field of a detection, found by the one-pass reader's field-by-field fallback
    def field(key: str, value: object):
        return lambda h: h["locations"][2]["detections"][1].update({key: value})

    for key, value, expected in [("cov_x", True, "a finite number"), ("cov_y", "wide",
                                 "a finite number"), ("time", None, "a finite number"),
                                 ("matches", 7.5, "an integer"), ("views", False, "an integer"),
                                 ("centroid", [1.0], "2 finite numbers"),
                                 ("box", [0, 0, 1, "x"], "4 finite numbers"),
                                 ("camera", 3, "a string"), ("body_x", 10 ** 400,
                                                            "a finite number")]:
        expect_error(broken(field(key, value)), f":locations[2].detections[1].{key}:",
                     expected)
    expect_error(broken(lambda h: h["locations"][2]["detections"][1].pop("cov_xy")),
                 ":locations[2].detections[1].cov_xy:", "missing")
    expect_error(broken(lambda h: h["locations"][2].update(index=5)), ":locations[2].index:")
    expect_error(broken(lambda h: h["locations"][0].update(view="north")),
                 ":locations[0].view:", "a finite number")
    expect_error(broken(lambda h: h["locations"][1]["views"][2].pop("pitch")),
                 ":locations[1].views[2].pitch:", "missing")
    expect_error(broken(lambda h: h["locations"][2]["views"].pop()), ":view_offsets:",
                 "9 integers")
    expect_error(broken(lambda h: h["models"][0].update(image_size="big")),
                 ":models[0].image_size:", "a list")
    expect_error(broken(lambda h: h["models"].pop()), ":offsets:", "4 integers")
    expect_error(broken(lambda h: h.update(world=3)), ":world:", "a string")
    expect_error(broken(lambda h: h["features"]["params"].update(k=[1])),
                 ":features.params.k:")


def test_load_time_of_a_realistic_map(tmp_path: Path) -> None:
    # 400 models x 500 SIFT descriptors (102 MB of float32), 100 locations x 90 detections.
    taught = make_map(models=400, keypoints=500, locations=100)
    start = time.perf_counter()
    save_map(taught, tmp_path / "big.vtm")
    saved_in = time.perf_counter() - start
    start = time.perf_counter()
    loaded = load_map(tmp_path / "big.vtm")
    loaded_in = time.perf_counter() - start
    size = (tmp_path / "big.vtm").stat().st_size / 1e6
    print(f"\nmap of {size:.0f} MB: saved in {saved_in:.2f} s, loaded in {loaded_in:.2f} s")
    assert sum(len(m.descriptors) for m in loaded.models) == sum(
        len(m.descriptors) for m in taught.models)
    np.testing.assert_array_equal(loaded.models[399].descriptors, taught.models[399].descriptors)


def test_a_zip_bomb_is_refused_before_its_data_is_read(saved: Path) -> None:
    """A 400 MB keypoints array of zeros deflates to about 0.4 MB: refused from the zip
    directory and the array header alone, before the 400 MB are read."""
    with np.load(saved, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    bomb = saved.parent / "bomb.vtm"
    with zipfile.ZipFile(bomb, "w", zipfile.ZIP_DEFLATED) as archive:
        for name, array in content.items():
            if name != "keypoints":
                with archive.open(f"{name}.npy", "w") as member:
                    np.lib.format.write_array(member, array)
        with archive.open("keypoints.npy", "w", force_zip64=True) as member:
            rows = 50_000_000  # (rows, 2) float32: 400 MB
            np.lib.format.write_array_header_1_0(
                member, {"descr": "<f4", "fortran_order": False, "shape": (rows, 2)})
            zeros = bytes(1 << 24)
            for _ in range(rows * 8 // len(zeros)):
                member.write(zeros)
    assert bomb.stat().st_size < 2_000_000
    expect_error(bomb, ":keypoints:", "inflates at most 50:1")


def test_an_array_header_that_does_not_match_its_entry_size(saved: Path) -> None:
    with np.load(saved, allow_pickle=False) as npz:
        content = {k: npz[k] for k in npz.files}
    liar = saved.parent / "liar.vtm"
    with zipfile.ZipFile(liar, "w") as archive:
        for name, array in content.items():
            with archive.open(f"{name}.npy", "w") as member:
                if name == "offsets":  # claims one more row than it holds
                    header = np.lib.format.header_data_from_array_1_0(array)
                    header["shape"] = (len(array) + 1,)
                    np.lib.format.write_array_header_1_0(member, header)
                    member.write(array.tobytes())
                else:
                    np.lib.format.write_array(member, array)
    expect_error(liar, ":offsets:", "its header says")


def test_a_crafted_header_with_nan_or_empty_images_is_refused(saved: Path) -> None:
    def nan_pose(header):
        header["locations"][0]["pose"] = [float("nan"), 0.0, 0.0]

    rewrite(saved, nan_pose)
    expect_error(saved, ":locations[0].pose:", "3 finite numbers")

    def empty_image(header):
        header["models"][0]["image_size"] = [0, 0]

    rewrite(saved, empty_image)
    expect_error(saved, ":models[0].image_size:", "at least 1 px")


def test_a_header_whose_features_no_backend_accepts_is_refused(saved: Path) -> None:
    def bad_nfeatures(header):
        header["features"]["params"]["upright"] = 3

    rewrite(saved, bad_nfeatures)
    expect_error(saved, ":features:", "feature parameters a backend accepts")
