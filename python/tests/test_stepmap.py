"""Tests of the stepmap Python bindings (python/).

Run against an installed tree:
    PYTHONPATH=$PREFIX/lib/python3/dist-packages /usr/bin/python3 -m pytest python/tests
Environment:
    STEPMAP_PREFIX     the install prefix: $STEPMAP_PREFIX/bin/stepmap makes the CLI's maps
    STEPMAP_RECORDING  a recording made by `stepmap sim --scene lab --frames 12 --seed 8`
    STEPMAP_REQUIRE_VULKAN=1 (CI) or CI=true: what would skip fails instead
Tests that need either, or a usable Vulkan device, skip and say which is missing.

What they hold the bindings to: the maps equal `stepmap map depth`'s cell for cell; layer reads
share memory; every malformed input raises the documented exception and leaves the maps as they
were; plans reach their goal around a wall; the file formats round-trip.
"""
import gc
import math
import os
import pathlib
import subprocess

import numpy as np
import pytest

import stepmap

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE.parent.parent / "tests" / "data"
GRID = (-2.0, -2.0, 4.0, 4.0, 0.01)  # `stepmap map depth`'s default --grid


def skip_or_fail(why):
    """A missing device or input is a visible skip, and a failure where CI asks for everything."""
    if os.environ.get("STEPMAP_REQUIRE_VULKAN") == "1" or os.environ.get("CI") == "true":
        pytest.fail(why + " (CI requires it)")
    pytest.skip(why)


def recording():
    folder = os.environ.get("STEPMAP_RECORDING")
    if not folder:
        skip_or_fail("STEPMAP_RECORDING is unset (a `stepmap sim --scene lab --frames 12 "
                    "--seed 8` recording)")
    return pathlib.Path(folder)


def vulkan_usable():
    return any(d["usable"] for d in stepmap.devices())


def require_vulkan():
    if not vulkan_usable():
        skip_or_fail("no usable Vulkan device (stepmap.devices(): %r)" % stepmap.devices())


# --- (a) the module ---------------------------------------------------------------------------

def test_import_and_devices():
    assert isinstance(stepmap.__version__, str) and stepmap.__version__.count(".") == 2
    assert issubclass(stepmap.Error, RuntimeError)
    devices = stepmap.devices()
    assert isinstance(devices, list)
    for d in devices:
        assert isinstance(d["name"], str) and isinstance(d["usable"], bool)
    assert stepmap.devices("no such device name") is not None  # never raises


def test_grid_from_extent():
    g = stepmap.Grid(*GRID)
    assert (g.width, g.height, g.shape) == (400, 400, (400, 400))
    assert (g.x0, g.y0, g.resolution) == (-2.0, -2.0, 0.01)
    assert g == stepmap.Grid.parse("-2,-2,4,4,0.01")
    with pytest.raises(stepmap.Error):
        stepmap.Grid(0, 0, -1, 1, 0.01)


# --- (b) the maps of a recording equal the CLI's ----------------------------------------------

def depth_frames():
    return stepmap.sensor_frames(recording(), sensor="depth", kinds=["tof", "depth"],
                                 robot="hrp2")


def depth_builder(backend, calibration):
    sensor = stepmap.RangeSensor(calibration.camera, radial=False, near=0.3, far=7.5,
                                 flying_jump=0.0, steep_cos=math.cos(70 * math.pi / 180),
                                 body_margin=0.03)
    return stepmap.MapBuilder(backend, stepmap.Grid(*GRID), ranges=[sensor], median_radius=1,
                              median_min_known=5)


def as_counts(metres, scale):
    counts = np.where(np.isnan(metres), 0.0, np.round(metres.astype(np.float64) * scale))
    return counts.astype(np.uint16)


def map_recording(backend, counts=False):
    """Every usable depth frame into a builder, as `stepmap map depth` replays them."""
    frames = depth_frames()
    calibration = frames["calibration"]
    builder = depth_builder(backend, calibration)
    merged = 0
    for f in frames["frames"]:
        if f["pose"] is None or f["body"] is None:
            continue
        try:
            depth = stepmap.read_depth_png16(f["file"], calibration.depth_scale)
        except stepmap.Error:
            continue
        if counts:
            depth = as_counts(depth, calibration.depth_scale)
        try:
            builder.update(f["index"], ranges=[(0, depth, f["pose"])], body=f["body"],
                           depth_scale=calibration.depth_scale)
        except stepmap.Error:
            assert not builder.device_lost
            continue  # refused: skipped, as the CLI does
        merged += 1
    builder.fetch(heights=True)
    assert merged > 0
    return builder


@pytest.fixture(scope="module")
def cli_heights(tmp_path_factory):
    prefix = os.environ.get("STEPMAP_PREFIX")
    if not prefix:
        skip_or_fail("STEPMAP_PREFIX is unset (the install prefix with bin/stepmap)")
    rec = recording()
    require_vulkan()  # `stepmap map depth` maps on the device
    out = tmp_path_factory.mktemp("cli") / "map"
    cmd = [str(pathlib.Path(prefix) / "bin" / "stepmap"), "map", "depth", "--recording",
           str(rec), "--sensor", "depth", "--ply", "-", "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    heights, grid = stepmap.read_height_map(out / "height.yaml")
    assert (grid.width, grid.height) == (400, 400)
    return heights


@pytest.fixture(scope="module")
def reference_builder():
    return map_recording("reference")


def test_reference_heights_match_cli(reference_builder, cli_heights):
    # The host reference computes in double, the device in float: the same cells are known, and
    # their heights agree to float rounding.
    heights = reference_builder.heights
    assert np.isfinite(heights).sum() > 1000
    assert np.array_equal(np.isfinite(heights), np.isfinite(cli_heights))
    known = np.isfinite(heights)
    assert np.abs(heights[known] - cli_heights[known]).max() <= 1e-6


def test_vulkan_heights_equal_cli(cli_heights):
    require_vulkan()
    builder = map_recording("vulkan")
    assert np.array_equal(builder.heights, cli_heights, equal_nan=True)


def test_uint16_counts_map_as_metres(reference_builder):
    counted = map_recording("reference", counts=True)
    assert np.isfinite(counted.heights).sum() > 1000
    assert np.array_equal(counted.heights, reference_builder.heights, equal_nan=True)


def test_sensor_frames_layout():
    frames = depth_frames()
    assert frames["sensor"]["name"] == "depth"
    assert frames["calibration"].depth_scale > 0
    posed = [f for f in frames["frames"] if f["pose"] is not None]
    assert posed and all(f["pose"].shape == (4, 4) for f in posed)
    assert all(isinstance(b, stepmap.BodyBox) for f in posed for b in (f["body"] or []))
    with pytest.raises(stepmap.Error):
        stepmap.sensor_frames(recording(), sensor="no such sensor")


# --- a small synthetic builder: a camera 1 m above a flat floor, looking down ------------------

CAMERA = dict(width=64, height=48, fx=40.0, fy=40.0, cx=31.5, cy=23.5)


def down_pose(z=1.0):
    pose = np.eye(4)
    pose[:3, :3] = [[1, 0, 0], [0, -1, 0], [0, 0, -1]]
    pose[2, 3] = z
    return pose


def floor_depth(metres=1.0):
    return np.full((CAMERA["height"], CAMERA["width"]), metres, np.float32)


@pytest.fixture
def small():
    sensor = stepmap.RangeSensor(stepmap.Camera(**CAMERA))
    builder = stepmap.MapBuilder("reference", stepmap.Grid(-1, -1, 2, 2, 0.02), ranges=[sensor])
    builder.update(0, ranges=[(0, floor_depth(), down_pose())], heights=True)
    return builder


# --- (c) layers are views, not copies ---------------------------------------------------------

def test_layer_reads_share_memory(small):
    a, b = small.heights, small.heights
    assert np.shares_memory(a, b)
    assert np.shares_memory(small.heights, small.heights)
    assert a.dtype == np.float32 and a.shape == (100, 100) and not a.flags.writeable
    assert np.isfinite(a).sum() > 1000 and np.nanmax(np.abs(a)) < 1e-3
    occupancy = small.occupancy
    assert occupancy.dtype == np.int8 and np.all(occupancy == -1)  # no camera: all unknown
    assert np.shares_memory(occupancy, small.occupancy)
    before = a.copy()
    small.update(1, ranges=[(0, floor_depth(0.9), down_pose(1.1))], heights=True)  # floor at 0.2
    assert np.shares_memory(a, small.heights)
    assert not np.array_equal(a, before, equal_nan=True)  # overwritten in place, as documented
    assert abs(np.nanmedian(a) - 0.2) < 1e-3


def test_a_view_keeps_its_builder_alive():
    sensor = stepmap.RangeSensor(stepmap.Camera(**CAMERA))
    builder = stepmap.MapBuilder("reference", stepmap.Grid(-1, -1, 2, 2, 0.02), ranges=[sensor])
    builder.update(0, ranges=[(0, floor_depth(), down_pose())], heights=True)
    view = builder.heights
    del builder
    gc.collect()
    assert np.isfinite(view).sum() > 1000


# --- (d) malformed input raises, and the maps stay as they were --------------------------------

def _nan_pose():
    p = down_pose()
    p[0, 3] = np.nan
    return p


def _scaled_pose():
    p = down_pose()
    p[:3, :3] *= 2
    return p


def _last_row_pose():
    p = down_pose()
    p[3, 0] = 0.5
    return p


GOOD = floor_depth()
BAD_UPDATES = {
    "float64 depth": (dict(ranges=[(0, GOOD.astype(np.float64), down_pose())]), ValueError,
                      ["ranges[0]", "dtype", "float32"]),
    "wrong shape": (dict(ranges=[(0, GOOD[:47], down_pose())]), ValueError,
                    ["ranges[0]", "shape", "(48, 64)"]),
    "sliced view": (dict(ranges=[(0, np.zeros((48, 128), np.float32)[:, ::2], down_pose())]),
                    ValueError, ["ranges[0]", "contiguous"]),
    "transposed view": (dict(ranges=[(0, np.ones((64, 48), np.float32).T, down_pose())]),
                        ValueError, ["ranges[0]", "contiguous"]),
    "a list, not an array": (dict(ranges=[(0, GOOD.tolist(), down_pose())]), ValueError,
                             ["ranges[0]", "NumPy"]),
    "NaN pose": (dict(ranges=[(0, GOOD, _nan_pose())]), ValueError,
                 ["ranges[0] pose", "finite"]),
    "non-rigid pose": (dict(ranges=[(0, GOOD, _scaled_pose())]), ValueError,
                       ["ranges[0] pose", "orthonormal"]),
    "last row": (dict(ranges=[(0, GOOD, _last_row_pose())]), ValueError,
                 ["ranges[0] pose", "last row"]),
    "3x3 pose": (dict(ranges=[(0, GOOD, np.eye(3))]), ValueError, ["ranges[0] pose", "4x4"]),
    "unknown sensor": (dict(ranges=[(3, GOOD, down_pose())]), ValueError,
                       ["ranges[0] sensor", "not set up"]),
    "image without camera": (dict(images=[(0, np.zeros((48, 64, 3), np.uint8), down_pose())]),
                             ValueError, ["images[0] sensor", "not set up"]),
    "uint16 without scale": (dict(ranges=[(0, np.ones((48, 64), np.uint16), down_pose())]),
                             ValueError, ["ranges[0]", "depth_scale"]),
    "not a tuple": (dict(ranges=[GOOD]), ValueError, ["ranges[0]", "tuple"]),
    "not a body box": (dict(ranges=[(0, GOOD, down_pose())], body=["box"]), ValueError,
                       ["body[0]", "BodyBox"]),
    "two frames of one sensor": (dict(ranges=[(0, GOOD, down_pose()), (0, GOOD, down_pose())]),
                                 stepmap.Error, ["two frames"]),
}


def test_malformed_updates_raise_and_change_nothing(small):
    small.update(1, ranges=[(0, floor_depth(0.9), down_pose(1.1))], heights=True)
    before = np.array(small.heights)
    for name, (kwargs, error, words) in BAD_UPDATES.items():
        # A frame that would change every cell, were it taken.
        with pytest.raises(error) as caught:
            small.update(2, heights=True, **kwargs)
        for word in words:
            assert word in str(caught.value), (name, str(caught.value))
        small.fetch(heights=True)
        assert np.array_equal(small.heights, before, equal_nan=True), name
    with pytest.raises(stepmap.Error, match="reserved"):
        small.update(2**32 - 1, ranges=[(0, GOOD, down_pose())], heights=True)
    with pytest.raises(ValueError, match="index"):
        small.update(-1, ranges=[(0, GOOD, down_pose())], heights=True)
    small.fetch(heights=True)
    assert np.array_equal(small.heights, before, equal_nan=True)


def test_library_errors_are_stepmap_errors(tmp_path):
    for reader, name in ((stepmap.read_height_map, "missing.yaml"),
                         (stepmap.read_occupancy_map, "missing.yaml"),
                         (stepmap.read_calibration, "missing.yaml"),
                         (stepmap.read_mocap, "missing.trc"),
                         (stepmap.read_depth_png16, "missing.png")):
        args = (tmp_path / name,)
        if reader is stepmap.read_depth_png16:
            args += (1000.0,)
        with pytest.raises(stepmap.Error, match="missing"):
            reader(*args)
    with pytest.raises(stepmap.Error):
        stepmap.MapBuilder("no such backend", stepmap.Grid(-1, -1, 2, 2, 0.02))
    with pytest.raises(ValueError, match="T_world_cam"):
        stepmap.Calibration().T_world_cam = np.full((4, 4), np.nan)


# --- (e) planning around a wall ---------------------------------------------------------------

def cell_centres(grid):
    xs = grid.x0 + (np.arange(grid.width) + 0.5) * grid.resolution
    ys = grid.y0 + (np.arange(grid.height) + 0.5) * grid.resolution
    return xs, ys


def walled_floor():
    grid = stepmap.Grid(-1.5, -1.0, 3.0, 2.0, 0.02)
    xs, ys = cell_centres(grid)
    cells = np.zeros(grid.shape, np.int8)
    cells[(ys[:, None] <= 0.3) & (xs[None, :] >= 0.0) & (xs[None, :] <= 0.1)] = 100
    return cells, grid


def final_feet(result):
    feet = {"left": result.start.left, "right": result.start.right}
    for step in result.steps:
        feet[step.foot] = (step.x, step.y, step.theta)
    return feet


def test_plan_walks_around_a_wall():
    cells, grid = walled_floor()
    goal = (1.0, -0.5, 0.0)
    result = stepmap.plan(start=(-1.0, -0.5, 0.0), goal=goal, occupancy=cells, grid=grid,
                          robot="hrp2", epsilon=2.0, deadline_s=60.0)
    assert result.found, result.reason
    assert result.status == "found" and len(result.steps) > 4 and result.cost > 0
    assert result.bound >= 1.0
    feet = final_feet(result)
    mid = [(feet["left"][k] + feet["right"][k]) / 2 for k in (0, 1)]
    assert math.hypot(mid[0] - goal[0], mid[1] - goal[1]) < 0.15
    assert max(s.y for s in result.steps) > 0.3  # around the wall's end, not through it
    for s in result.steps:
        i = int((s.x - grid.x0) / grid.resolution)
        j = int((s.y - grid.y0) / grid.resolution)
        assert cells[j, i] != 100, s


def test_plan_on_heights_alone_and_bad_arguments():
    cells, grid = walled_floor()
    heights = np.where(cells == 100, 1.0, 0.0).astype(np.float32)  # a 1 m wall
    result = stepmap.plan((-1.0, -0.5, 0.0), (1.0, -0.5, 0.0), heights=heights, grid=grid,
                          epsilon=2.0, deadline_s=60.0)
    assert result.found, result.reason
    assert max(s.y for s in result.steps) > 0.3
    with pytest.raises(ValueError, match="start"):
        stepmap.plan((0.0, float("nan"), 0.0), (1.0, 0.0, 0.0), occupancy=cells, grid=grid)
    with pytest.raises(ValueError, match="occupancy"):
        stepmap.plan((0, 0, 0), (1, 0, 0), occupancy=cells.astype(np.int16), grid=grid)
    with pytest.raises(ValueError, match="grid"):
        stepmap.plan((0, 0, 0), (1, 0, 0), occupancy=cells)
    with pytest.raises(stepmap.Error):
        stepmap.plan((0, 0, 0), (1, 0, 0), occupancy=cells, grid=grid, robot="no such robot")


# --- (f) file formats -------------------------------------------------------------------------

def test_occupancy_and_height_maps_round_trip(tmp_path):
    grid = stepmap.Grid(-1.0, -0.5, 0.8, 0.6, 0.02)
    rng = np.random.default_rng(8)
    cells = rng.choice(np.array([-1, 0, 100], np.int8), size=grid.shape)
    stepmap.write_occupancy_map(tmp_path / "occ.yaml", cells, grid)
    read, read_grid = stepmap.read_occupancy_map(tmp_path / "occ.yaml")
    assert read.dtype == np.int8 and np.array_equal(read, cells)
    assert read_grid.shape == grid.shape
    assert abs(read_grid.x0 - grid.x0) < 1e-9 and abs(read_grid.y0 - grid.y0) < 1e-9

    heights = rng.uniform(-0.1, 0.5, size=grid.shape).astype(np.float32)
    heights[rng.random(grid.shape) < 0.2] = np.nan
    stepmap.write_height_map(tmp_path / "h.yaml", heights, grid)
    read, read_grid = stepmap.read_height_map(tmp_path / "h.yaml")
    assert read.dtype == np.float32 and np.array_equal(read, heights, equal_nan=True)
    assert read_grid.shape == grid.shape

    with pytest.raises(ValueError, match="shape"):
        stepmap.write_height_map(tmp_path / "x.yaml", heights.T, grid)
    with pytest.raises(ValueError, match="dtype"):
        stepmap.write_occupancy_map(tmp_path / "x.yaml", cells.astype(np.uint8), grid)


def test_calibration_round_trips(tmp_path):
    camera = stepmap.Camera(640, 480, 500.0, 501.0, 319.5, 239.5,
                            distortion=[0.1, -0.05, 0.001, 0.002, 0.01])
    calibration = stepmap.Calibration(camera, depth_scale=1000.0)
    calibration.T_world_cam = stepmap.upright_pose(0.5, 0.0, 1.2, 0.3)
    stepmap.write_calibration(tmp_path / "cam.yaml", calibration)
    read = stepmap.read_calibration(tmp_path / "cam.yaml")
    c = read.camera
    assert (c.width, c.height) == (640, 480)
    assert (c.fx, c.fy, c.cx, c.cy) == pytest.approx((500.0, 501.0, 319.5, 239.5))
    assert c.distortion == pytest.approx([0.1, -0.05, 0.001, 0.002, 0.01, 0, 0, 0])
    assert read.depth_scale == pytest.approx(1000.0)
    assert np.allclose(read.T_world_cam, calibration.T_world_cam)


def test_trc_and_c3d_trials():
    trc_path = DATA / "mocap" / "motion-analysis" / "Res16bits.trc"
    trc = stepmap.read_trc(trc_path)
    assert trc["positions"].shape == (100, 44, 3) and trc["positions"].dtype == np.float64
    assert len(trc["labels"]) == 44 and trc["labels"][0] == "R.TETE"
    assert trc["rate_hz"] == 100.0 and trc["units"] == "mm" and trc["times"].shape == (100,)
    unseen = np.isnan(trc["positions"]).all(axis=2)
    assert unseen.sum() == 5 and np.isnan(trc["positions"]).sum() == 15
    c3d = stepmap.read_c3d(trc_path.with_suffix(".c3d"))
    assert c3d["positions"].shape == (100, 44, 3)
    assert np.array_equal(np.isnan(c3d["positions"]), np.isnan(trc["positions"]))
    assert np.nanmax(np.abs(c3d["positions"] - trc["positions"])) < 1e-8
    assert stepmap.read_mocap(trc_path)["labels"] == trc["labels"]


def test_trials_and_images_round_trip(tmp_path):
    trc = stepmap.read_trc(DATA / "mocap" / "motion-analysis" / "Res16bits.trc")
    stepmap.write_mocap(tmp_path / "t.trc", trc["labels"], trc["positions"], trc["times"],
                        trc["rate_hz"])
    again = stepmap.read_mocap(tmp_path / "t.trc")
    assert again["labels"] == trc["labels"]
    assert np.allclose(again["positions"], trc["positions"], atol=1e-8, equal_nan=True)
    image = np.random.default_rng(1).integers(0, 256, size=(12, 20, 3), dtype=np.uint8)
    stepmap.write_png(tmp_path / "i.png", image)
    assert np.array_equal(stepmap.read_image(tmp_path / "i.png"), image)
    with pytest.raises(ValueError, match="contiguous"):
        stepmap.write_png(tmp_path / "j.png", image[:, ::2])


def test_the_example_in_docs_api_runs():
    """docs/API.md's Python example, run as written, on a flat floor seen from 1 m."""
    doc = (HERE.parent.parent / "docs" / "API.md").read_text().splitlines()
    start = doc.index("<!-- python-example -->") + 2
    end = next(i for i in range(start, len(doc)) if doc[i].startswith("```"))
    backend = "vulkan" if vulkan_usable() else "reference"
    code = "\n".join(doc[start:end]).replace('"vulkan"', repr(backend))
    here = {"depth_uint16": np.full((480, 640), 5000, np.uint16),
            "T_world_camera": stepmap.look_at([1.0, 0.4, 1.0], [1.001, 0.4, 0.0])}
    exec(compile(code, "docs/API.md", "exec"), here)
    assert here["plan"].found, here["plan"].reason
    assert np.isfinite(here["heights"]).sum() > 10000
