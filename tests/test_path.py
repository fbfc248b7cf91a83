"""RbfPath (paper Eq. 29-36): fit quality on analytic curves, analytic derivatives against finite differences,
the arc-length parametrization, orientation through more than pi, several demonstrations, projection
against a brute-force search, CSV loading and bad input."""

import numpy as np
import pytest
from scipy.spatial import cKDTree

from vg_drake.paths.quality import REFERENCE_CURVES, REFERENCE_NORMAL, fit_deviation, reference_samples
from vg_drake.paths.rbf_path import RbfPath, tangent_frame_quaternions
from vg_drake.robot.spatial import rotation_matrix_log

CURVES = REFERENCE_CURVES
NORMAL = REFERENCE_NORMAL
# Tolerances at m = 40 kernels (the measured values are in docs/framework.md's table).
POSITION_TOLERANCE_M = {"circle": 5e-5, "helix": 5e-5, "wiggle": 1e-4}
ORIENTATION_TOLERANCE_RAD = np.radians(1.0)
SPEED_TOLERANCE = 2e-3


def samples(name, count=400):
    return reference_samples(CURVES[name], count)


def fit_errors(path: RbfPath, name: str) -> tuple[float, float]:
    return fit_deviation(path, CURVES[name])


@pytest.mark.parametrize("name", sorted(CURVES))
def test_fit_quality_with_40_kernels(name):
    """Position error, orientation error and |dp/ds| - 1 stay below the stated tolerances."""
    path = RbfPath.fit(*samples(name), num_kernels=40)
    position_error, orientation_error = fit_errors(path, name)
    assert position_error < POSITION_TOLERANCE_M[name]
    assert orientation_error < ORIENTATION_TOLERANCE_RAD
    assert path.speed_error() < SPEED_TOLERANCE


def test_fit_improves_with_more_kernels():
    """On the wiggle the position error falls by more than 10x from 20 to 40 kernels."""
    coarse = fit_errors(RbfPath.fit(*samples("wiggle"), num_kernels=20), "wiggle")[0]
    fine = fit_errors(RbfPath.fit(*samples("wiggle"), num_kernels=40), "wiggle")[0]
    assert fine < coarse / 10


def test_arc_length_parametrization():
    """s is arc length: the circle's length is 0.9 * 2 pi * 0.2 m and |J_sp| = 1 within 2e-3 everywhere."""
    path = RbfPath.fit(*samples("circle"), num_kernels=40)
    assert path.length == pytest.approx(1.8 * np.pi * 0.2, rel=1e-4)
    for s in np.linspace(0.0, path.length, 50):
        assert np.linalg.norm(path.point(s).J_s[3:]) == pytest.approx(1.0, abs=SPEED_TOLERANCE)


@pytest.mark.parametrize("name", sorted(CURVES))
def test_path_jacobian_and_its_derivative_match_finite_differences(name):
    """J_s = [w_s; p'] and dJ_s/ds against central differences of the pose and of J_s (h = 1e-6 m)."""
    path = RbfPath.fit(*samples(name), num_kernels=40)
    h = 1e-6
    for s in np.linspace(0.01, path.length - 0.01, 9):
        ahead, here, behind = path.point(s + h), path.point(s), path.point(s - h)
        dp = (ahead.X_WP.translation() - behind.X_WP.translation()) / (2 * h)
        R_ahead, R_behind = ahead.X_WP.rotation().matrix(), behind.X_WP.rotation().matrix()
        w = rotation_matrix_log(R_ahead @ R_behind.T) / (2 * h)
        scale = np.linalg.norm(here.J_s)
        np.testing.assert_allclose(here.J_s, np.r_[w, dp], atol=1e-6 * scale)
        dJ = (ahead.J_s - behind.J_s) / (2 * h)
        np.testing.assert_allclose(here.dJ_s, dJ, atol=1e-5 * max(1.0, np.linalg.norm(dJ)))


def test_position_and_tangent_agree_with_the_point_and_a_central_difference():
    """position_and_tangent(s) is point(s)'s position and its normalized J_sp (exactly: the same sums), and
    the tangent matches a central difference of the positions (h = 1e-6 m, to 1e-6)."""
    path = RbfPath.fit(*samples("wiggle"), num_kernels=40)
    h = 1e-6
    for s in np.linspace(0.01, path.length - 0.01, 9):
        p, tangent = path.position_and_tangent(s)
        point = path.point(s)
        np.testing.assert_array_equal(p, point.X_WP.translation())
        np.testing.assert_array_equal(tangent, point.J_s[3:] / np.linalg.norm(point.J_s[3:]))
        difference = (path.position_and_tangent(s + h)[0] - path.position_and_tangent(s - h)[0]) / (2 * h)
        np.testing.assert_allclose(tangent, difference / np.linalg.norm(difference), atol=1e-6)


def test_orientation_turns_through_more_than_pi_without_a_singularity():
    """Along the circle the ring frame turns by 324 deg: every orientation is a proper rotation and the
    angular rate per metre stays the curvature 1/r = 5 rad/m about W z."""
    path = RbfPath.fit(*samples("circle"), num_kernels=40)
    for s in np.linspace(0.0, path.length, 200):
        point = path.point(s)
        R = point.X_WP.rotation().matrix()
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(point.J_s[:3], [0.0, 0.0, 5.0], atol=0.02)


def interior_position_error(path: RbfPath, name: str) -> float:
    """The position error leaving out 3 % at each end (where the fit follows the first and last samples)."""
    return fit_deviation(path, CURVES[name], trim=0.03)[0]


def test_several_demonstrations_are_averaged():
    """Three noisy demonstrations (0.3 mm noise, 300/400/500 samples) of the circle fit it better than one.
    About 35 samples fall on each of the 34 kernels, so the noise averages to 0.3/sqrt(35) = 0.05 mm and
    its largest excursion inside stays below 3 sigma = 0.15 mm; at the ends, within the noise."""
    rng = np.random.default_rng(4)
    demos, frames = [], []
    for count in (300, 400, 500):
        points = CURVES["circle"](np.linspace(0.0, 1.0, count)) + rng.normal(scale=3e-4, size=(count, 3))
        demos.append(points)
        frames.append(tangent_frame_quaternions(CURVES["circle"](np.linspace(0.0, 1.0, count)), NORMAL))
    path = RbfPath.fit(demos, frames, num_kernels=30)
    single = RbfPath.fit(demos[0], frames[0], num_kernels=30)
    assert interior_position_error(path, "circle") < 1.5e-4
    assert interior_position_error(path, "circle") < interior_position_error(single, "circle")
    assert fit_errors(path, "circle")[0] < 3 * 3e-4


# -- closest point ------------------------------------------------------------------------------------

# A curly planar wire that comes back near itself without crossing: an Archimedean spiral whose 2.5 turns
# are 2 cm apart.
THETA = np.linspace(0.0, 5 * np.pi, 1000)
CURLY = np.c_[
    (0.04 + 0.02 * THETA / (2 * np.pi)) * np.cos(THETA),
    (0.04 + 0.02 * THETA / (2 * np.pi)) * np.sin(THETA),
    0 * THETA,
]
CURLY_PATH = RbfPath.fit(CURLY, num_kernels=80)
DENSE_S = np.linspace(0.0, CURLY_PATH.length, 400001)
DENSE_P = CURLY_PATH.positions(DENSE_S)
DENSE_TREE = cKDTree(DENSE_P)  # the same exhaustive answer as an argmin over all samples, faster


def brute_force(p):
    """The s of the nearest of 400001 samples (7 um apart) of the fitted wire."""
    return DENSE_S[DENSE_TREE.query(p)[1]]


def test_cold_projection_matches_brute_force():
    """For 100 random points within 5 mm of the curly wire, the projection is the dense search's s, with the
    default 2 mm search grid and a 5 mm one."""
    rng = np.random.default_rng(0)
    for _ in range(100):
        p = CURLY_PATH.positions([rng.uniform(0, CURLY_PATH.length)])[0] + rng.uniform(-5e-3, 5e-3, 3) * [
            1,
            1,
            0,
        ]
        result = CURLY_PATH.project(p)
        assert result.s == pytest.approx(brute_force(p), abs=2e-5)
        assert result.global_search
        # A search grid of its own (the grids' samples are kept per grid_m): the same point.
        assert CURLY_PATH.project(p, grid_m=0.005).s == pytest.approx(brute_force(p), abs=2e-5)


def test_warm_projection_tracks_a_moving_point():
    """A point moving along the wire 3 mm off it, projected each step from the previous s, matches the dense
    search at every step without a global search."""
    previous = 0.0
    for s_true in np.linspace(0.0, CURLY_PATH.length, 600):
        point = CURLY_PATH.point(s_true)
        normal = np.cross([0.0, 0.0, 1.0], point.J_s[3:])
        p = point.X_WP.translation() + 3e-3 * normal
        result = CURLY_PATH.project(p, previous)
        assert not result.global_search
        assert result.s == pytest.approx(brute_force(p), abs=2e-5)
        previous = result.s


def test_warm_projection_keeps_its_branch_where_the_wire_comes_back():
    """Where two branches come close, a point pushed towards the other branch (nearer to it than to its own)
    stays projected on its own branch when tracked; a cold projection jumps to the other one."""
    gaps = []
    coarse_s, coarse_p = DENSE_S[::40], DENSE_P[::40]
    for s in np.linspace(0.05, CURLY_PATH.length - 0.05, 400):
        p = CURLY_PATH.positions([s])[0]
        far = np.abs(coarse_s - s) > 0.05
        distances = np.linalg.norm(coarse_p[far] - p, axis=1)
        gaps.append((distances.min(), s, coarse_s[far][np.argmin(distances)]))
    gap, s_own, s_other = min(gaps)
    p_own, p_other = CURLY_PATH.positions([s_own, s_other])
    p = p_own + 0.6 * (p_other - p_own)  # nearer to the other branch
    tracked = CURLY_PATH.project(p, s_own, lost_distance_m=0.015)
    assert abs(tracked.s - s_own) < 0.01  # still on its own branch
    assert not tracked.global_search
    cold = CURLY_PATH.project(p)
    assert abs(cold.s - s_other) < 0.01
    assert gap < 0.025  # the wire does come back near itself


def test_lost_tracking_falls_back_to_the_global_search():
    """A point far from the warm start's branch is found by the global search."""
    p = CURLY_PATH.positions([0.8 * CURLY_PATH.length])[0] + [0.0, 0.0, 1e-3]
    result = CURLY_PATH.project(p, 0.1 * CURLY_PATH.length)
    assert result.global_search
    assert result.s == pytest.approx(brute_force(p), abs=2e-5)


# -- files and bad input --------------------------------------------------------------------------------


def test_from_csv_with_and_without_quaternions(tmp_path):
    """A CSV of positions (with a plane normal for the tangent frame) or of poses loads into the same path."""
    points, frames = samples("circle")
    plain = tmp_path / "wire.csv"
    plain.write_text("x,y,z\n" + "\n".join(",".join(f"{v:.9f}" for v in row) for row in points))
    posed = tmp_path / "poses.csv"
    posed.write_text(
        "x,y,z,qw,qx,qy,qz\n"
        + "\n".join(",".join(f"{v:.9f}" for v in np.r_[p, q]) for p, q in zip(points, frames, strict=True))
    )
    from_positions = RbfPath.from_csv(plain, plane_normal_W=NORMAL)
    from_poses = RbfPath.from_csv(posed)
    assert from_positions.length == pytest.approx(1.8 * np.pi * 0.2, rel=1e-4)
    for s in np.linspace(0, from_poses.length, 7):
        a, b = from_positions.point(s).X_WP, from_poses.point(s).X_WP
        np.testing.assert_allclose(a.translation(), b.translation(), atol=1e-6)
        np.testing.assert_allclose(a.rotation().matrix(), b.rotation().matrix(), atol=1e-5)


@pytest.mark.parametrize(
    "make, message",
    [
        (
            lambda: RbfPath.fit(CURVES["circle"](np.linspace(0, 1, 30)), num_kernels=40),
            "has 30 samples, fewer than the 44 kernels",
        ),
        (
            lambda: RbfPath.fit(CURLY, parameter=np.r_[np.arange(999.0), 10.0]),
            "parameter\\[0\\] must increase strictly; it goes from 998.0 to 10.0 at sample 998",
        ),
        (
            lambda: RbfPath.fit(CURLY, np.tile([1.0, 0.1, 0.0, 0.0], (1000, 1))),
            "must be unit quaternions, row 0",
        ),
        (lambda: RbfPath.fit(CURLY, np.full((1000, 4), np.nan)), "rows of four finite numbers"),
        (lambda: RbfPath.fit(CURLY, width_factor=0.0), "width_factor must be positive"),
        (lambda: RbfPath.fit(CURLY, num_kernels=2), "num_kernels must be an integer >= 3, got 2"),
        (lambda: RbfPath.fit(np.r_[CURLY, CURLY[-1:]]), "repeats a sample"),
        (lambda: CURLY_PATH.point(-0.01), "s must lie on the path, in \\[0, .*\\] m, got -0.01"),
        (lambda: CURLY_PATH.point(CURLY_PATH.length + 0.01), "s must lie on the path"),
        (lambda: CURLY_PATH.project([0.0, np.nan, 0.0]), "p_W must be three finite coordinates"),
        (
            lambda: tangent_frame_quaternions(np.c_[THETA, 0 * THETA, 0 * THETA], [1.0, 0.0, 0.0]),
            "is parallel to the path tangent",
        ),
    ],
)
def test_bad_input_is_rejected(make, message):
    """Each malformed input raises ValueError saying what is wrong and showing the value."""
    with pytest.raises(ValueError, match=message):
        make()


def test_csv_errors_name_the_file_and_the_problem(tmp_path):
    """A CSV without x/y/z columns, or with a non-number, is rejected naming the file."""
    missing = tmp_path / "missing.csv"
    missing.write_text("x,y\n0,1\n")
    with pytest.raises(ValueError, match=r"missing.csv: missing column\(s\) \['z'\]"):
        RbfPath.from_csv(missing)
    garbled = tmp_path / "garbled.csv"
    garbled.write_text("x,y,z\n0,1,abc\n")
    with pytest.raises(ValueError, match=r"garbled\.csv: a value is not a number"):
        RbfPath.from_csv(garbled)


def test_a_closed_path_is_periodic_and_smooth_through_its_seam():
    """A loop fitted with closed=True (a 0.1 m circle, its tangent frame turning once about the normal):
    its length is the circle's to 1e-6, s is arc length (|dp/ds| = 1 to 1e-5), it is evaluated at any s as
    at s mod length, the pose and J_s are continuous through the seam, and a point near the seam projects
    onto it from either side."""
    from vg_drake.paths.rbf_path import tangent_frame_quaternions

    angle = np.linspace(0.0, 2 * np.pi, 300, endpoint=False)
    points = np.c_[0.5 + 0.1 * np.cos(angle), 0.1 * np.sin(angle), np.full(300, 0.3)]
    path = RbfPath.fit(points, tangent_frame_quaternions(points, [0, 0, 1]), num_kernels=30, closed=True)
    length = path.length
    assert path.closed and length == pytest.approx(2 * np.pi * 0.1, rel=1e-6)
    assert path.speed_error() < 1e-5
    for s in (0.05, 0.3):
        for laps in (-1, 1, 3):
            np.testing.assert_allclose(path.positions([s + laps * length]), path.positions([s]), atol=1e-12)
    before, after = path.point(length - 1e-6), path.point(1e-6)
    # (2e-6 m of arc apart: the frame turns by 2e-5 rad between them)
    np.testing.assert_allclose(before.X_WP.GetAsMatrix4(), after.X_WP.GetAsMatrix4(), atol=5e-5)
    np.testing.assert_allclose(before.J_s, after.J_s, atol=1e-4)
    near_seam = np.array([0.6 + 0.002, 0.0005, 0.3])
    for guess in (0.001, length - 0.001, None):
        projection = path.project(near_seam, guess)
        assert projection.s == pytest.approx(0.0005, abs=2e-5) and projection.distance_m == pytest.approx(
            0.002, abs=1e-5
        )
    with pytest.raises(ValueError, match="a closed path needs four or more rows"):
        RbfPath.fit(points[:3], closed=True)
