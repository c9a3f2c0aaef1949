"""vantage.load_cloud and vantage.save_cloud: PCD files (PCL's format) and PLY files, hand-built
bytes decoded exactly, organized clouds as (H, W, 3), the VIEWPOINT as a 4x4 pose."""
import math
import struct

import numpy as np
import pytest

import vantage


def pcd_header(w, h, data, viewpoint="0 0 0 1 0 0 0", fields="x y z", size="4 4 4", typ="F F F"):
    return ("VERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nWIDTH %d\nHEIGHT %d\nVIEWPOINT %s\nPOINTS %d\nDATA %s\n"
            % (fields, size, typ, w, h, viewpoint, w * h, data)).encode()


def test_load_cloud_organized_binary_with_viewpoint(tmp_path):
    nan = float("nan")
    pts = [(1.0, 2.0, 3.0), (nan, nan, nan), (-0.5, 0.25, 4.0), (7.0, 8.0, 9.0), (0.0, 0.0, 1.0), (nan, nan, nan)]
    # At (1, 2, 3), turned 90 degrees about z (PCL's order: qw first).
    c = math.sqrt(0.5)
    body = b"".join(struct.pack("<3fB", *p, 9) for p in pts)  # a uint8 field after z, skipped
    path = tmp_path / "o.pcd"
    path.write_bytes(pcd_header(3, 2, "binary", "1 2 3 %.17g 0 0 %.17g" % (c, c), "x y z label", "4 4 4 1", "F F F U") + body)
    points, viewpoint = vantage.load_cloud(str(path))
    assert points.shape == (2, 3, 3)
    np.testing.assert_array_equal(points[0, 0], [1, 2, 3])
    np.testing.assert_array_equal(points[0, 2], [-0.5, 0.25, 4])
    np.testing.assert_array_equal(points[1, 0], [7, 8, 9])
    assert np.isnan(points[0, 1]).all() and np.isnan(points[1, 2]).all()
    expected = np.array([[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]], dtype=float)
    np.testing.assert_allclose(viewpoint, expected, atol=1e-12)


def test_load_cloud_unorganized_ply_and_pcd(tmp_path):
    ply = tmp_path / "a.ply"
    ply.write_bytes(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                    b"property float z\nend_header\n1 2 3\n4 5 6\n")
    points, viewpoint = vantage.load_cloud(str(ply))
    np.testing.assert_array_equal(points, [[1, 2, 3], [4, 5, 6]])
    np.testing.assert_array_equal(viewpoint, np.eye(4))
    pcd = tmp_path / "a.pcd"
    pcd.write_bytes(pcd_header(2, 1, "ascii") + b"1 2 3\n4 5 6\n")
    points, _ = vantage.load_cloud(str(pcd))
    assert points.shape == (2, 3)
    np.testing.assert_array_equal(points, [[1, 2, 3], [4, 5, 6]])


def test_save_cloud_round_trips(tmp_path):
    rng = np.random.default_rng(3)
    points = rng.uniform(-2, 2, (4, 5, 3)).astype(np.float32).astype(np.float64)
    points[1, 2] = np.nan
    pose = np.eye(4)
    pose[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # 90 degrees about y
    pose[:3, 3] = [0.5, -1, 2]
    for ascii in (False, True):
        path = tmp_path / ("r%d.pcd" % ascii)
        vantage.save_cloud(str(path), points, viewpoint=pose, ascii=ascii)
        assert path.read_bytes().count(b"DATA ascii" if ascii else b"DATA binary") == 1
        back, vp = vantage.load_cloud(str(path))
        assert back.shape == (4, 5, 3)
        np.testing.assert_array_equal(np.isnan(back), np.isnan(points))
        ok = ~np.isnan(points)
        np.testing.assert_array_equal(back[ok], points[ok])  # float32 values, exactly
        np.testing.assert_allclose(vp, pose, atol=1e-12)
    vantage.save_cloud(str(tmp_path / "n.pcd"), points.reshape(-1, 3))
    back, vp = vantage.load_cloud(str(tmp_path / "n.pcd"))
    assert back.shape == (20, 3)
    np.testing.assert_array_equal(vp, np.eye(4))


def test_cloud_file_errors_name_the_file_and_the_field(tmp_path):
    bad = tmp_path / "bad.pcd"
    bad.write_bytes(pcd_header(2, 1, "ascii").replace(b"POINTS 2", b"POINTS 3") + b"1 2 3\n4 5 6\n")
    with pytest.raises(vantage.Error, match=r"bad.pcd'.*POINTS: 3 is not WIDTH \* HEIGHT = 2 \* 1"):
        vantage.load_cloud(str(bad))
    vp = tmp_path / "vp.pcd"
    vp.write_bytes(pcd_header(1, 1, "ascii", "0 0 0 0 0 0 0") + b"1 2 3\n")
    with pytest.raises(vantage.Error, match="VIEWPOINT: the quaternion"):
        vantage.load_cloud(str(vp))
    with pytest.raises(vantage.Error, match="must end in .pcd"):
        vantage.save_cloud(str(tmp_path / "x.ply"), np.zeros((1, 3)))
    with pytest.raises(vantage.Error, match=r"points must have shape \(N, 3\)"):
        vantage.save_cloud(str(tmp_path / "x.pcd"), np.zeros((2, 2)))
    with pytest.raises(vantage.Error, match="save_cloud: viewpoint: pose must be a rigid transform"):
        vantage.save_cloud(str(tmp_path / "x.pcd"), np.zeros((1, 3)), viewpoint=2 * np.eye(4))
