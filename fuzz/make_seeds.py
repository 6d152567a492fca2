#!/usr/bin/env python3
"""Writes the hand-made seed inputs under fuzz/seeds/<target>/ (a few hundred bytes each).

Each seed is a tiny valid file or a near-miss of one (truncated, a wrong count), so the fuzzer
starts from every branch of the header parsing. No seed is copied from ../shared/data. The
files have no extension because .gitignore ignores *.bvh, *.c3d and *.npy.
Run: python3 fuzz/make_seeds.py
"""
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    d = os.path.join(HERE, "seeds", target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# ---------------------------------------------------------------- BVH
BVH_TWO_JOINTS = """HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0 10 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
0 90 0 0 0 0 10 20 30
1 90 0 45 -45 1e-3 0 0 +5
"""
write("bvh", "two_joints", BVH_TWO_JOINTS)
write("bvh", "crlf_bom", "\ufeff" + BVH_TWO_JOINTS.replace("\n", "\r\n"))
write("bvh", "truncated_frames", BVH_TWO_JOINTS.replace("Frames: 2", "Frames: 3"))
write("bvh", "position_channels_on_child", """HIERARCHY
ROOT a
{
OFFSET 1 2 3
CHANNELS 3 Xrotation Yrotation Zrotation
JOINT b
{
OFFSET 0 1 0
CHANNELS 6 Zposition Xposition Yposition Yrotation Zrotation Xrotation
}
}
ROOT c
{
OFFSET 0 0 0
CHANNELS 1 Yrotation
}
MOTION
Frames: 1
Frame Time: 0.008333
1 2 3 4 5 6 7 8 9 10
""")

# ---------------------------------------------------------------- C3D
def c3d(processor="intel", integer=False, points=2, frames=3, labels=("LASI", "RASI"),
        analog=0, truncate=None):
    """A C3D with the header, one parameter block and `frames` frames of `points` markers."""
    big = processor == "mips"
    e = ">" if big else "<"
    proc_byte = {"intel": 84, "dec": 85, "mips": 86}[processor]

    def f32(v):
        if processor == "dec":  # VAX F-floating: IEEE bits of 4v, words swapped
            if v == 0:
                return b"\0\0\0\0"
            b = struct.pack("<f", v * 4)
            return b[2:4] + b[0:2]
        return struct.pack(e + "f", v)

    def i16(v):  # int16, or a uint16 frame number above 32767
        return struct.pack(e + "H", v & 0xFFFF)

    scale = 0.1 if integer else -1.0
    params = bytearray()

    def record(gid, name, body):
        params.extend(bytes([len(name), gid & 0xFF]) + name.encode())
        params.extend(i16(2 + len(body)))
        params.extend(body)

    def param(name, typ, dims, data):
        record(1, name, bytes([typ & 0xFF, len(dims)]) + bytes(dims) + data + b"\0")

    record(-1, "POINT", b"\0")
    param("USED", 2, [], i16(points))
    param("SCALE", 4, [], f32(scale))
    param("RATE", 4, [], f32(100.0))
    param("DATA_START", 2, [], i16(3))
    param("FRAMES", 2, [], i16(frames))
    param("UNITS", -1, [2], b"mm")
    width = max(len(x) for x in labels) if labels else 1
    param("LABELS", -1, [width, len(labels)], b"".join(x.ljust(width).encode() for x in labels))
    # the last record's next-offset is 0
    section = bytearray([1, 0x50, 1, proc_byte]) + params
    section += b"\0" * (512 - len(section))

    header = bytearray(512)
    header[0] = 2
    header[1] = 0x50
    header[2:4] = i16(points)
    header[4:6] = i16(analog)
    header[6:8] = i16(1)
    header[8:10] = i16(frames)
    header[12:16] = f32(scale)
    header[16:18] = i16(3)
    header[20:24] = f32(100.0)

    data = bytearray()
    for f in range(min(frames, 4)):
        for p in range(points):
            xyz = (10.0 * p + f, 20.0 + f, 30.0 - p)
            residual = -1.0 if (f == 1 and p == 0) else 0.0
            if integer:
                data += b"".join(i16(int(round(v / 0.1))) for v in xyz) + i16(int(residual))
            else:
                data += b"".join(f32(v) for v in xyz) + f32(residual)
        for _ in range(analog):
            data += i16(0) if integer else f32(0.0)
    data += b"\0" * ((-len(data)) % 512)
    out = bytes(header + section + data)
    return out[:truncate] if truncate else out


write("c3d", "intel_float", c3d())
write("c3d", "intel_int16", c3d(integer=True))
write("c3d", "mips_float", c3d(processor="mips"))
write("c3d", "dec_int16_analog", c3d(processor="dec", integer=True, analog=2))
write("c3d", "more_points_than_labels", c3d(points=3, labels=("A",)))
write("c3d", "header_claims_65535_frames", c3d(frames=65535, truncate=1536 + 64))

# ---------------------------------------------------------------- NPY
def npy(shape, descr="<f4", fortran=False, version=1, values=None, header_extra=""):
    n = 1
    for d in shape:
        n *= d
    shape_txt = "(" + ", ".join(str(d) for d in shape) + ("," if len(shape) == 1 else "") + ")"
    header = "{'descr': '%s', 'fortran_order': %s, 'shape': %s, %s}" % (
        descr, "True" if fortran else "False", shape_txt, header_extra)
    lensize = 2 if version == 1 else 4
    pad = (-(6 + 2 + lensize + len(header) + 1)) % 64
    header += " " * pad + "\n"
    out = b"\x93NUMPY" + bytes([version, 0])
    out += struct.pack("<H" if version == 1 else "<I", len(header)) + header.encode()
    if values is None:
        values = [float(i) * 0.5 for i in range(n)]
        if n > 4:
            values[4] = float("nan")
    n = len(values)  # a seed may hold fewer values than its shape claims
    fmt = {"<f4": "<%df", ">f4": ">%df", "<f8": "<%dd", ">f8": ">%dd",
           "<i2": "<%dh", "<i4": "<%di"}[descr]
    if "i" in descr:
        values = [0 if v != v else int(v) for v in values]
    return out + struct.pack(fmt % n, *values)


write("npy", "f4_frames_points_xyz", npy((4, 2, 3)))
write("npy", "f8_big_endian_fortran", npy((2, 3, 3), descr=">f8", fortran=True))
write("npy", "i2_points_frames", npy((15, 2, 3), descr="<i2"))
write("npy", "f4_2d_v2", npy((3, 6), version=2))
write("npy", "f4_extra_channels", npy((2, 2, 4), descr="<i4"))
write("npy", "shape_claims_1e12_frames", npy((1000000000000, 53, 3), values=[0.0, 1.0, 2.0]))

# ---------------------------------------------------------------- JSON
write("json", "web_layout", json.dumps([[[0, 1, 2], [0.5, 1.5, 2.5]], [[1, 1, 1], None]]))
write("json", "choreo_object", json.dumps({
    "format": "choreo-motion", "version": 1, "fps": 60, "up": "y", "unit": "cm",
    "names": ["a", "b"], "edges": [{"from": [0], "to": [1]}],
    "frames": [[0, 0, 0, 1, 1, 1], [0, 0.1, 0, 1, None, 1]],
    "valid": [[1, 1], [1, 0]],
    "skeleton": {"parents": [-1, 0], "offsets": [[0, 0, 0], [1, 0, 0]],
                 "channels": [{"order": "ZXY", "translation": True,
                               "names": ["Xposition", "Yposition", "Zposition",
                                         "Zrotation", "Xrotation", "Yrotation"]},
                              {"order": "ZXY", "translation": False, "names": []}]}}))
write("json", "object_without_names", '{"format":"choreo-motion","version":1,'
      '"frames":[[1,2,3],[4,5,6]]}')

# ---------------------------------------------------------------- CSV
write("csv", "frame_column", "frame,LKNE_x,LKNE_y,LKNE_z,RKNE_x,RKNE_y,RKNE_z\n"
      "0,1,2,3,4,5,6\n1,1.5,,3,4,5,6\n")
write("csv", "time_column_crlf", "time,a:X,a:Y,a:Z,a:residual\r\n0.0,1,2,3,0\r\n"
      "0.01,1,2,3,0\r\n0.02,NaN,2,3,-1\r\n")
write("csv", "quoted_no_lead", '"hip x","hip y","hip z"\n+1e-3,2,3\n\n4,5,6\n')

# ---------------------------------------------------------------- model file
def model(meta, weights=b"W" * 8, optimizer=b""):
    m = json.dumps(meta).encode()
    return (b"CHOREOMD" + struct.pack("<II", 1, 0) +
            struct.pack("<QQQ", len(m), len(weights), len(optimizer)) + m + weights + optimizer)


SHAPE = {"points": 2, "fps": 30.0, "names": ["a", "b"], "up": "y", "unit": "cm",
         "edges": [[[0], [1]]],
         "skeleton": {"parents": [-1, 0], "offsets": [[0, 0, 0], [0, 1, 0]],
                      "channels": [{"rotation_order": "ZXY", "has_translation": True,
                                    "names": ["Xposition"]},
                                   {"rotation_order": "", "has_translation": False,
                                    "names": []}]}}
write("model", "rnn_with_shape", model({
    "family": "rnn", "choreo_version": "0.1.0", "options": {"rnn": {"hidden": 8}, "preset": "x"},
    "points": 2, "dims": 6, "fps": 30, "up": "y", "unit": "cm",
    "pca": {"components": 3, "explained": 0.9},
    "data": {"files": ["a"], "frames": 10, "fingerprint": "abc"},
    "training": {"step": 3, "epoch": 1, "loss": 0.5, "best_val_loss": 0.4, "seconds": 1.0},
    "shape": SHAPE}, optimizer=b"O" * 4))
write("model", "minimal", model({"family": "pose-ae"}, weights=b""))
write("model", "shape_without_skeleton", model({"family": "seq-vae", "shape": dict(SHAPE, skeleton=None)}))
print("seeds written under", os.path.join(HERE, "seeds"))
