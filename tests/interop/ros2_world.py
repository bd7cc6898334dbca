"""The worlds ros2_robot.py simulates: a rectangular room whose walls are the map's border,
with axis-aligned boxes in it that the map may leave out (hidden obstacles, seen only by
the lidar). Everything is analytic (segment intersection, point-to-rectangle distance),
so a test's expectations can be worked out by hand."""
import math
from dataclasses import dataclass, field

# TurtleBot3 Waffle: the disk that holds its footprint.
ROBOT_RADIUS = 0.22


@dataclass
class Box:
    xmin: float
    ymin: float
    xmax: float
    ymax: float

    @staticmethod
    def centred(cx, cy, side):
        h = side / 2.0
        return Box(cx - h, cy - h, cx + h, cy + h)

    def corners(self):
        return [
            (self.xmin, self.ymin),
            (self.xmax, self.ymin),
            (self.xmax, self.ymax),
            (self.xmin, self.ymax),
        ]

    def distance(self, x, y):
        """From a point to the box: 0 inside (the disk then overlaps it anyway)."""
        dx = max(self.xmin - x, 0.0, x - self.xmax)
        dy = max(self.ymin - y, 0.0, y - self.ymax)
        return math.hypot(dx, dy)


@dataclass
class World:
    width: float
    height: float
    # Obstacles in the room but not on the map.
    hidden: list = field(default_factory=list)

    def segments(self):
        outline = [Box(0.0, 0.0, self.width, self.height)] + list(self.hidden)
        out = []
        for box in outline:
            c = box.corners()
            out.extend((c[i], c[(i + 1) % 4]) for i in range(4))
        return out

    def clearance(self, x, y, radius=ROBOT_RADIUS):
        """Signed gap between a disk at (x, y) and the nearest wall or box: < 0 is contact."""
        walls = min(x, self.width - x, y, self.height - y)
        boxes = min((b.distance(x, y) for b in self.hidden), default=math.inf)
        return min(walls, boxes) - radius

    def ray(self, x, y, angle, max_range):
        """Distance along a ray to the first wall or box face; inf when beyond max_range."""
        dx, dy = math.cos(angle), math.sin(angle)
        best = math.inf
        for (ax, ay), (bx, by) in self.segments():
            t = _ray_segment(x, y, dx, dy, ax, ay, bx, by)
            if t is not None and t < best:
                best = t
        return best if best <= max_range else math.inf

    def occupancy(self, resolution):
        """The map: the room with its border cells occupied (100), the rest free (0), and
        the hidden boxes left out. Row-major from the origin (0, 0), as OccupancyGrid."""
        w = int(round(self.width / resolution))
        h = int(round(self.height / resolution))
        data = []
        for row in range(h):
            border_row = row in (0, h - 1)
            data.extend(100 if border_row or col in (0, w - 1) else 0 for col in range(w))
        return w, h, data


def _ray_segment(px, py, dx, dy, ax, ay, bx, by):
    """t >= 0 with p + t d on segment a-b, or None (parallel rays miss: a ray grazing a
    face along its length hits the faces at its ends instead)."""
    ex, ey = bx - ax, by - ay
    denom = dx * ey - dy * ex
    if abs(denom) < 1e-12:
        return None
    qx, qy = ax - px, ay - py
    t = (qx * ey - qy * ex) / denom
    s = (qx * dy - qy * dx) / denom
    if t < 0.0 or s < 0.0 or s > 1.0:
        return None
    return t


def make_world(name):
    if name == "room":
        return World(6.0, 4.0, [Box.centred(3.0, 2.0, 0.4)])
    if name == "open":
        return World(6.0, 4.0, [])
    raise ValueError(f"unknown world {name!r} (room, open)")


WORLD_NAMES = ("room", "open")
