"""Map files: map_server and Moving AI loaders, the writer, and errors that name the file."""

import math

import numpy as np
import pytest
from PIL import Image

from rotornav import World
from rotornav.io.map_server import MapFileError, read_map, write_map
from rotornav.world import load, walls_from_occupancy, write_world_map
from rotornav.world.movingai import read_movingai
from conftest import sample_points


def random_occupancy(seed, shape=(37, 53), p=0.3):
    return np.random.default_rng(seed).random(shape) < p


@pytest.mark.parametrize("seed", range(5))
def test_walls_lie_exactly_on_occupied_free_pixel_edges(seed):
    occ = random_occupancy(seed)
    segs = walls_from_occupancy(occ, 1.0)
    rows, cols = occ.shape
    padded = np.pad(occ, 1)
    # Every unit piece of every segment separates an occupied pixel from a free one...
    covered = set()
    for x0, y0, x1, y1 in segs:
        if y0 == y1:  # horizontal, on the line y = y0 between pixel rows y0 - 1 and y0
            for c in range(int(min(x0, x1)), int(max(x0, x1))):
                assert padded[int(y0), c + 1] != padded[int(y0) + 1, c + 1]
                covered.add(("h", int(y0), c))
        else:
            assert x0 == x1
            for r in range(int(min(y0, y1)), int(max(y0, y1))):
                assert padded[r + 1, int(x0)] != padded[r + 1, int(x0) + 1]
                covered.add(("v", r, int(x0)))
    # ... and every such pixel edge is covered by a segment, once.
    want = {("h", k, c) for k in range(rows + 1) for c in range(cols) if padded[k, c + 1] != padded[k + 1, c + 1]}
    want |= {("v", r, k) for r in range(rows) for k in range(cols + 1) if padded[r + 1, k] != padded[r + 1, k + 1]}
    assert covered == want
    # Merged: no segment starts where another of the same direction ends (runs are maximal).
    starts = {("h" if y0 == y1 else "v", x0, y0) for x0, y0, x1, y1 in segs}
    for x0, y0, x1, y1 in segs:
        assert ("h" if y0 == y1 else "v", x1, y1) not in starts


def test_map_server_write_then_read_gives_the_same_walls(tmp_path):
    from rotornav.world import generate

    from matplotlib.path import Path as Polygon
    from scipy.spatial import cKDTree

    world = generate("office", 4)
    res = 0.05
    write_world_map(world, tmp_path / "world.yaml", res)
    back = load(tmp_path / "world.yaml")
    # The walls became the pixels whose centres they hold, their outlines straightened to
    # within a pixel (map_straighten_px): every original face point is within one pixel
    # diagonal and that pixel of a loaded wall and back (a symmetric Hausdorff bound). A face
    # inside another solid (a desk pushed against a cabinet) is no surface: the map keeps
    # their union's outline, so those points are left out, found by matplotlib's
    # point-in-polygon test on the generator's polygons (four to twelve consecutive sides).
    bound = res * (math.sqrt(2) + 1.0) + 1e-9
    step = res / 10  # the k-d tree's samples of the other side read at most step / 2 more than the exact distance
    ours = sample_points(world.segments, res / 4)
    loops, start = [], 0
    for k in range(len(world.segments)):
        if np.allclose(world.segments[k, 2:], world.segments[start, :2]):
            loops.append(Polygon(world.segments[start:k + 1, :2]))
            start = k + 1
    assert start == len(world.segments) and len(loops) > 100  # every side lies in a closed polygon
    buried = np.zeros(len(ours), dtype=bool)
    for loop in loops:
        buried |= loop.contains_points(ours, radius=-1e-6) & loop.contains_points(ours, radius=1e-6)
    assert 0 < buried.sum() < 0.05 * len(ours)  # office-4 has such faces, and few
    far, _ = cKDTree(sample_points(back.segments, step)).query(ours[~buried])
    assert far.max() <= bound + step / 2
    far, _ = cKDTree(sample_points(world.segments, step)).query(sample_points(back.segments, res / 4))
    assert far.max() <= bound + step / 2
    # And a second round trip of the loaded walls reproduces its own image exactly.
    m1 = read_map(tmp_path / "world.yaml")
    write_map(tmp_path / "again.yaml", m1.occupied, m1.resolution_m, (m1.origin_x, m1.origin_y))
    m2 = read_map(tmp_path / "again.yaml")
    np.testing.assert_array_equal(m1.occupied, m2.occupied)
    assert (m2.origin_x, m2.origin_y) == pytest.approx((m1.origin_x, m1.origin_y))


def test_the_writer_fills_each_polygon_by_its_pixel_centres():
    """A slanted thick wall, a post too small for a pixel centre and a wall of one face, against
    each pixel centre's point-in-polygon test (matplotlib's, not ours) and the outline raster."""
    from matplotlib.path import Path as Polygon

    from rotornav import _core
    from rotornav.world import world_raster

    res = 0.05
    c, s = math.cos(0.3), math.sin(0.3)  # a 3 m x 0.23 m wall turned 17 deg: faces at any offset to the pixels
    corners = [(1.0 + c * u - s * v, 1.0 + s * u + c * v) for u, v in ((0, 0), (3, 0), (3, 0.23), (0, 0.23))]
    wall = [(*corners[k], *corners[(k + 1) % 4]) for k in range(4)]
    post = [(3.012 + 0.015 * math.cos(a), 0.512 + 0.015 * math.sin(a), 3.012 + 0.015 * math.cos(b), 0.512 + 0.015 * math.sin(b))
            for a, b in zip(np.arange(6) * math.pi / 3, np.arange(1, 7) * math.pi / 3)]  # 3 cm across, inside one pixel
    line = [(0.2, 2.6, 2.9, 2.6)]  # one face: no polygon
    world = World.from_segments(wall + post + line)
    occupied, x0, y0 = world_raster(world, res, 0.5)
    rows, cols = occupied.shape
    cy, cx = np.mgrid[0:rows, 0:cols]
    centres = np.column_stack((x0 + (cx.ravel() + 0.5) * res, y0 + (cy.ravel() + 0.5) * res))
    inside = Polygon(corners).contains_points(centres).reshape(rows, cols)
    drawn = _core.rasterize_segments(np.array(post + line), x0, y0, res, rows, cols).astype(bool)
    np.testing.assert_array_equal(occupied, inside | drawn)
    assert inside.sum() > 250  # the wall is solid, not its outline: about 3 x 0.23 m / 0.05^2 = 276 pixels
    assert drawn.sum() >= 1 + 54 and not (inside & drawn).any()  # the post's pixel and the line's, apart from the wall


def test_a_polygon_inside_another_is_a_hole_and_one_inside_that_a_wall_again(tmp_path):
    """A map's walls come back as contours: a ring's outer outline holds its free inside, which
    holds a desk. Written again, the ring and the desk are drawn and the inside is not, against
    matplotlib's point-in-polygon test of each pixel centre; and a generated office written,
    read and written again keeps its walls (the second image within the first's pixels, grown by
    one for the straightening)."""
    from matplotlib.path import Path as Polygon
    from scipy.ndimage import binary_dilation

    from rotornav.world import generate, world_raster

    def loop(points):
        return [(*points[k], *points[(k + 1) % len(points)]) for k in range(len(points))]

    outer = [(0.0, 0.0), (4.0, 0.0), (4.3, 3.0), (0.0, 3.0)]
    inner = [(0.2, 0.2), (3.8, 0.2), (4.07, 2.8), (0.2, 2.8)][::-1]  # a contour's hole runs the other way
    desk = [(1.0, 1.0), (2.2, 1.0), (2.2, 1.6), (1.0, 1.6)]
    occupied, x0, y0 = world_raster(World.from_segments(loop(outer) + loop(inner) + loop(desk)), 0.05, 0.5)
    rows, cols = occupied.shape
    cy, cx = np.mgrid[0:rows, 0:cols]
    centres = np.column_stack((x0 + (cx.ravel() + 0.5) * 0.05, y0 + (cy.ravel() + 0.5) * 0.05))
    held = [Polygon(p).contains_points(centres).reshape(rows, cols) for p in (outer, inner, desk)]
    np.testing.assert_array_equal(occupied, (held[0] & ~held[1]) | held[2])

    write_world_map(generate("office", 0), tmp_path / "a.yaml")
    write_world_map(load(tmp_path / "a.yaml"), tmp_path / "b.yaml")
    a, b = read_map(tmp_path / "a.yaml"), read_map(tmp_path / "b.yaml")
    # b's pixels in a's frame (both frames on multiples of 5 cm; row 0 at the lowest y)
    placed = np.zeros_like(a.occupied)
    down, left = round((b.origin_y - a.origin_y) / 0.05), round((b.origin_x - a.origin_x) / 0.05)
    for r, c in np.argwhere(b.occupied):
        if 0 <= r + down < placed.shape[0] and 0 <= c + left < placed.shape[1]:
            placed[r + down, c + left] = True
    assert placed.sum() == b.occupied.sum()  # every wall pixel of b lies in a's frame
    assert not (placed & ~binary_dilation(a.occupied)).any()  # nothing drawn where no wall was (the building not filled)
    assert (a.occupied & ~binary_dilation(placed)).sum() < 0.01 * a.occupied.sum()  # and the walls all there


def test_map_server_honours_negate_threshold_origin_and_png(tmp_path):
    grey = np.array([[0, 100, 200, 255], [255, 255, 0, 90]], dtype=np.uint8)  # row 0 = top
    Image.fromarray(grey).save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.6\n")
    m = read_map(tmp_path / "m.yaml")
    # occupancy p = (255 - v) / 255 > 0.6  <=>  v < 102: values 0, 100, 90 are occupied.
    np.testing.assert_array_equal(m.occupied[::-1], grey < 102)
    (tmp_path / "n.yaml").write_text("image: m.png\nresolution: 0.5\norigin: [-1.0, 2.0, 0.0]\nnegate: 1\noccupied_thresh: 0.6\n")
    np.testing.assert_array_equal(read_map(tmp_path / "n.yaml").occupied[::-1], grey / 255 > 0.6)
    world = load(tmp_path / "m.yaml")
    # The lone occupied pixel at the top-left covers x in [-1, -0.5], y in [2.5, 3].
    assert world.nearest_distance([-0.75], [2.75])[0] == pytest.approx(0.25)


def test_map_server_origin_yaw_rotates_the_walls(tmp_path):
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 1] = True
    segs = walls_from_occupancy(occ, 1.0, 10.0, 0.0, math.pi / 2)
    # The centre pixel's square [1, 2] x [1, 2], turned 90 deg about (10, 0): x in [8, 9], y in [1, 2].
    assert segs[:, [0, 2]].min() == pytest.approx(8.0) and segs[:, [0, 2]].max() == pytest.approx(9.0)
    assert segs[:, [1, 3]].min() == pytest.approx(1.0) and segs[:, [1, 3]].max() == pytest.approx(2.0)


def movingai_maps(data):
    return sorted((data / "movingai" / "maps").rglob("*.map"))


def test_shared_movingai_maps_load_and_rays_agree_with_the_cells(shared_data):
    rng = np.random.default_rng(0)
    maps = movingai_maps(shared_data)
    assert len(maps) >= 10
    for path in maps:
        blocked = read_movingai(path)
        text = path.read_text().replace("\r", "").split("\n")
        h = int(next(line.split()[1] for line in text if line.startswith("height")))
        assert blocked.shape[0] == h
        world = load(path, cell_m=0.5)
        # From a passable cell's centre, a ray along +x meets the first blocked cell (or the
        # map's edge) after the free cells in between: an analytic count on the characters.
        free = np.argwhere(~blocked)
        for r, c in free[rng.integers(len(free), size=20)]:
            run = 0
            while c + run + 1 < blocked.shape[1] and not blocked[r, c + run + 1]:
                run += 1
            x = (c + 0.5) * 0.5
            y = (blocked.shape[0] - 1 - r + 0.5) * 0.5  # file row 0 is the top
            got = world.cast(x, y, np.array([0.0]), 1e4)[0]
            assert got == pytest.approx((run + 0.5) * 0.5, abs=1e-9), path.name


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text) if isinstance(text, str) else p.write_bytes(text)
    return p


@pytest.mark.parametrize(
    "yaml_text, image, message",
    [
        ("resolution: 0.05\norigin: [0, 0, 0]\n", None, "missing key(s) image"),
        ("image: m.pgm\norigin: [0, 0, 0]\n", None, "missing key(s) resolution"),
        ("image: m.pgm\nresolution: -0.05\norigin: [0, 0, 0]\n", b"P5\n2 2\n255\n\x00\x00\x00\x00", "resolution must be a positive"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"P5\n4 4\n255\n\x00\x00\x00", "cannot decode image (OSError: image file is truncated"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"P7\n2 2\n255\n" + bytes(12), "cannot decode image"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"P2\n2 2\n255\n0 x 255 255\n", "cannot decode image"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"\x89PNG\r\n\x1a\n" + bytes(30), "cannot decode image"),
        # The cases: an all-black image is no hollow box, an all-white one no empty world.
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"P6\n2 2\n255\n" + bytes(12), "every pixel of m.pgm is occupied"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", b"P5\n2 2\n255\n" + bytes([254] * 4), "no pixel of m.pgm is occupied"),
        ("image: m.pgm\nresolution: true\norigin: [0, 0, 0]\n", b"P5\n2 2\n255\n\x00\xfe\xfe\xfe", "resolution must be a number, got True"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, .nan, 0]\n", b"P5\n2 2\n255\n\x00\xfe\xfe\xfe", "origin must hold finite numbers"),
        ("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nmode: fancy\n", b"P5\n2 2\n255\n\x00\xfe\xfe\xfe", "mode must be trinary"),
        ("image: [m.pgm]\nresolution: 0.05\norigin: [0, 0, 0]\n", None, "image must be a file name"),
        (b"\xff\xfe\x00binary", None, "not a text file"),
        ("image: gone.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n", None, "does not exist"),
        ("image: m.pgm\nresolution: 0.05\norigin: zero\n", b"P5\n1 1\n255\n\x00", "origin must be [x, y, yaw]"),
        ("image: m.pgm\nresolution: [0.05\n", None, "not valid YAML"),
    ],
)
def test_bad_map_server_files_name_file_and_problem(tmp_path, yaml_text, image, message):
    if image is not None:
        write(tmp_path, "m.pgm", image)
    y = write(tmp_path, "map.yaml", yaml_text)
    with pytest.raises(MapFileError) as info:
        load(y)
    assert "map.yaml" in str(info.value) or "m.pgm" in str(info.value)
    assert message in str(info.value)


def test_sixteen_bit_images_are_read_at_their_depth(tmp_path):
    """A 16-bit PNG or PGM, walls 0 and floor 65535, with a row of mid-grey 30000 (occupancy
    1 - 30000 / 65535 = 0.54, under map_server's 0.65: free). Read as 8-bit, every wall was
    lost; read at their depth, the wall is the one row drawn black, and the grey row is free."""
    from PIL import Image

    pixels = np.full((20, 30), 65535, dtype=np.uint16)
    pixels[5, 3:27] = 0  # a wall along one row (row 5 from the top)
    pixels[12, 3:27] = 30000  # mid-grey: free for map_server (occupancy 0.54 < 0.65)
    Image.fromarray(pixels).save(tmp_path / "m16.png")
    (tmp_path / "m16.pgm").write_bytes(b"P5\n30 20\n65535\n" + pixels.astype(">u2").tobytes())
    for image in ("m16.png", "m16.pgm"):
        y = write(tmp_path, f"{image}.yaml", f"image: {image}\nresolution: 0.1\norigin: [0, 0, 0]\n")
        m = read_map(y)
        rows = np.nonzero(m.occupied.any(axis=1))[0]
        assert rows.tolist() == [20 - 1 - 5], image  # row 0 of occupied is the lowest y
        assert m.occupied.sum() == 24


def test_bad_movingai_files(tmp_path):
    p = write(tmp_path, "short.map", "type octile\nheight 3\nwidth 4\nmap\n....\n..\n....\n")
    with pytest.raises(MapFileError, match=r"short.map:6: map row 1 has 2 cells, header says width 4"):
        load(p)
    p = write(tmp_path, "nohead.map", "type octile\nwidth 4\nmap\n....\n")
    with pytest.raises(MapFileError, match="nohead.map: header lacks height"):
        load(p)
    with pytest.raises(MapFileError, match="unknown map format '.txt'"):
        load(write(tmp_path, "x.txt", "hello"))
    with pytest.raises(MapFileError, match="no such file"):
        load(tmp_path / "absent.yaml")
    # The cases: binary bytes, an empty map, a map with no passable cell.
    with pytest.raises(MapFileError, match="bin.map: not a text file"):
        load(write(tmp_path, "bin.map", b"type octile\nheight 1\nwidth 2\nmap\n\xff\xfe\n"))
    with pytest.raises(MapFileError, match="empty.map: height and width must be at least 1"):
        load(write(tmp_path, "empty.map", "type octile\nheight 0\nwidth 0\nmap\n"))
    with pytest.raises(MapFileError, match="blocked.map: no passable cell"):
        load(write(tmp_path, "blocked.map", "type octile\nheight 2\nwidth 3\nmap\n@@T\nTT@\n"))


def test_plain_pgm_is_read_too(tmp_path):
    write(tmp_path, "p.pgm", "P2\n# a comment\n3 2\n255\n0 255 255\n255 255 0\n")
    write(tmp_path, "p.yaml", "image: p.pgm\nresolution: 1.0\norigin: [0, 0, 0]\n")
    m = read_map(tmp_path / "p.yaml")
    np.testing.assert_array_equal(m.occupied[::-1], [[True, False, False], [False, False, True]])
    assert isinstance(load(tmp_path / "p.yaml"), World)
