#!/usr/bin/env python3
"""Writes the small sample volumes in this folder (deterministic; stdlib only).

The files are committed; run this only to regenerate them:  python3 samples/make_samples.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def rvf(name, w, h, d, fn):
    data = bytes(fn(x, y, z) for z in range(d) for y in range(h) for x in range(w))
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(struct.pack(">HHH", w, h, d))
        f.write(data)


def fmt(v):
    if isinstance(v, float):
        return repr(v)
    return str(v)


def avf(name, w, h, d, frames, chans, bpc, header, fn):
    lines = [f"# {name}: written by samples/make_samples.py",
             f"WIDTH {w}", f"HEIGHT {h}", f"SLICES {d}", f"FRAMES {frames}"]
    lines += [f"{k} {v}" for k, v in header]
    lines += [f"BPC {bpc}", f"CHANNELS {chans}"]
    for t in range(frames):
        for z in range(d):
            lines.append(f"# Frame {t}, slice {z}" if frames > 1 else f"# Slice {z}")
            for y in range(h):
                row = []
                for x in range(w):
                    for c in range(chans):
                        row.append(fmt(fn(x, y, z, t, c)))
                lines.append(" ".join(row))
    with open(os.path.join(HERE, name), "w") as f:
        f.write("\n".join(lines) + "\n")


# A 4x4x4 grid of white cubes (the same voxels as Virvo's checkercube.rvf).
rvf("checker32.rvf", 32, 32, 32,
    lambda x, y, z: 255 if (x % 8 < 4 and y % 8 < 4 and z % 8 < 4) else 0)

# A soft sphere, brighter towards the centre; not a cube, so axis mix-ups show.
def sphere(x, y, z, c=(19.5, 15.5, 11.5), r=11.0):
    dist = math.sqrt((x - c[0]) ** 2 + (y - c[1]) ** 2 + ((z - c[2]) * 1.3) ** 2)
    return max(0, min(255, int(round(255 * (1 - dist / r))))) if dist < r else 0
rvf("sphere40x32x24.rvf", 40, 32, 24, sphere)

# 16-bit ramp with anisotropic spacing and an off-centre position.
avf("ramp16.avf", 12, 10, 6, 1, 1, 2,
    [("MIN", 0), ("MAX", 1), ("XDIST", 0.5), ("YDIST", 1), ("ZDIST", 2.5),
     ("XPOS", 10), ("YPOS", -4.25), ("ZPOS", 3), ("TIME", 1)],
    lambda x, y, z, t, c: (x * 4099 + y * 317 + z * 10007) % 65536)

# Two time steps of an 8-bit RGB volume.
avf("rgb2frames.avf", 8, 6, 4, 2, 3, 1,
    [("MIN", 0), ("MAX", 1), ("TIME", 0.5)],
    lambda x, y, z, t, c: (x * 32 if c == 0 else y * 40 if c == 1 else z * 60) ^ (t * 17))

# Float data with negative values and a declared range.
avf("float_field.avf", 10, 8, 5, 1, 1, 4,
    [("MIN", -2.5), ("MAX", 2.5), ("XDIST", 1.25), ("YDIST", 1.25), ("ZDIST", 1.25)],
    lambda x, y, z, t, c: round(2.5 * math.sin(x * 0.7) * math.cos(y * 0.5) * (1 - z / 5.0), 6))
