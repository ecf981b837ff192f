#!/usr/bin/env python3
"""Hostile-input suite for the animkit CLI (Python 3 standard library only).

Generates, deterministically, hostile variants of every file format animkit reads (glTF JSON
and GLB, BVH, Acclaim ASF/AMC, C3D, TRC, OBJ, OpenSim .osim, marker-set JSON, OpenSim IK-task XML) and of a
few option values, writes each into a fresh temporary directory, runs the CLI on it under
resource limits (address space, no core files, wall-clock timeout) and checks:

 1. the exit code is 0 or 1 (no signal, no timeout; 2 only where an option value is the
    hostile part, since a bad option value is a usage error);
 2. exit 1: stderr (after any "warning:" lines) starts with "animkit: error:", names the
    hostile input (path or basename; for option cases the option), and leaks no raw C++ text
    (std::bad_alloc, vector::reserve, [json.exception ..., terminate called, ...); cases that
    know their problem (ASF/AMC structure) expect exit 1 and the words that name it;
 3. exit 1: nothing was created in the temporary directory (no output, no *.tmp* file);
    exit 0: no *.tmp* file was left behind;
 4. exit 0: stdout is UTF-8, every JSON it prints parses with strict numbers (no NaN,
    Infinity, overflowing literals) and has no null where a number belongs (world matrices,
    positions, ...); outputs written (.glb/.gltf/.json/.bvh/.obj/.trc/.png) hold no NaN/null
    numbers either;
 5. a buffer/image URI or symlink that leaves the file's folder must not load (exit != 0);
    with --allow-external-uris a "../" URI to a legitimate buffer must load (skipped when the
    CLI does not know the option).

Usage: hostile_inputs.py --cli build/animkit --data ../shared/data [--only SUBSTRING]... [--list]
       [--keep-failed DIR] (inputs of failing cases kept there; the printed command then runs as is)
       [--show] (every run's exit code and stderr) [--verbose] (passing cases and the slowest runs)
       hostile_inputs.py --data ../shared/data --emit-corpus READER OUTDIR: writes the main input
       file of every case for READER (gltf, bvh, c3d, trc, osim, obj, iktasks, markerset, asf, amc, mot) into
       OUTDIR as a libFuzzer seed corpus (fuzz/make_corpus.cmake) and exits without the CLI
"""

import argparse
import base64
import concurrent.futures
import copy
import errno
import json
import math
import os
import random
import re
import resource
import shutil
import signal
import stat
import struct
import zlib
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
MASTER_SEED = 20240601

FORBIDDEN = ['std::bad_alloc', 'vector::reserve', 'vector::_M', 'basic_string', '[json.exception', 'stoi', 'stod',
             'terminate called']
# Keys whose values (scalars or nested lists) must be numbers wherever they appear in the JSON
# animkit prints or writes.
NUMERIC_KEYS = {'world', 'positions', 'rotation', 'translation', 'scale', 'matrix', 'min', 'max', 'weights', 'target',
                'position', 'position_error', 'orientation_error', 'offset', 'rms_error_m', 'max_error_m',
                'mean_rms_error_m', 'max_error_m_overall', 'mean_error_m', 'start', 'end', 'duration', 'time',
                'frame_time', 'rate', 'solve_frames_per_second'}
HUGE_OFFSET = 18446744073709551600  # 2^64 - 16


# --------------------------------------------------------------------------------------------
# Cases
# --------------------------------------------------------------------------------------------

class Symlink:
    def __init__(self, target):
        self.target = target


class Fifo:
    pass


class Variant:
    """One hostile input set: make() returns {relative path: bytes | Symlink | Fifo}; `main` is
    the hostile file (the one an error must name)."""

    def __init__(self, cls, seed, label, make, main, kind='normal'):
        self.cls, self.seed, self.label, self._make, self.main, self.kind = cls, seed, label, make, main, kind
        self._lock = threading.Lock()
        self._files = None
        self.uses = 0

    def files(self):
        with self._lock:
            if self._files is None:
                self._files = self._make()
            return self._files

    def release(self):
        with self._lock:
            self.uses -= 1
            if self.uses <= 0:
                self._files = None


class Case:
    def __init__(self, variant, verb, argv, outputs=(), json_out=False, allow_usage=False, names=(), kind=None,
                 expect_ok=False, expect_err=()):
        self.variant, self.verb, self.argv = variant, verb, list(argv)
        self.outputs, self.json_out, self.allow_usage = list(outputs), json_out, allow_usage
        self.names = list(names)
        self.expect_err = list(expect_err)  # exit 1 with each of these in the message
        self.kind = kind or variant.kind
        self.expect_ok = expect_ok or self.kind == 'seed'
        seed = variant.seed + (':' + variant.label if variant.label else '')
        self.name = '%s/%s/%s' % (variant.cls, seed, verb)


CASES = []
_case_names = set()


def add(variant, verbs):
    for v in verbs:
        c = Case(variant, **v)
        n, k = c.name, 2
        while c.name in _case_names:
            c.name = '%s#%d' % (n, k)
            k += 1
        _case_names.add(c.name)
        variant.uses += 1
        CASES.append(c)


def verb(name, argv, outputs=(), json_out=False, **kw):
    return dict(verb=name, argv=argv, outputs=outputs, json_out=json_out, **kw)


def rng_for(*parts):
    return random.Random('%d/%s' % (MASTER_SEED, '/'.join(str(p) for p in parts)))


# --------------------------------------------------------------------------------------------
# Generic byte mutations
# --------------------------------------------------------------------------------------------

def truncations(data, extra=()):
    n = len(data)
    pts = sorted({p for p in [n // 10, n // 2, (9 * n) // 10, n - 1] + list(extra) if 0 <= p < n})
    return [(('at=%d' % p), data[:p]) for p in pts]


def flip_bytes(data, rng, count, lo=0, hi=None):
    b = bytearray(data)
    hi = len(b) if hi is None else min(hi, len(b))
    if hi <= lo:
        return bytes(b)
    for _ in range(count):
        i = rng.randrange(lo, hi)
        b[i] ^= rng.randrange(1, 256)
    return bytes(b)


def digit_flips(text, rng, count):
    """Changes `count` digits outside JSON strings (indices, counts, offsets) to other digits."""
    spots, in_str, esc = [], False, False
    for i, ch in enumerate(text):
        if in_str:
            if esc:
                esc = False
            elif ch == 92:
                esc = True
            elif ch == 34:
                in_str = False
        elif ch == 34:
            in_str = True
        elif 48 <= ch <= 57:
            spots.append(i)
    b = bytearray(text)
    for _ in range(min(count, len(spots))):
        i = rng.choice(spots)
        b[i] = rng.choice([c for c in b'0123456789' if c != b[i]])
    return bytes(b)


NUM_RE = re.compile(rb'(?<![A-Za-z_])[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?')
HOSTILE_TOKENS = [b'1e300', b'-1e300', b'1e39', b'nan', b'inf', b'-inf', b'1e309', b'1e-400', b'0x1p3', b'--1', b'1,5', b'+',
                  b'99999999999999999999', b'-0', b'1e-320']


def token_flips(data, rng, count, lo=0):
    """Replaces `count` numeric tokens (after byte `lo`) by hostile number spellings."""
    spots = [m.span() for m in NUM_RE.finditer(data, lo)]
    if not spots:
        return data, []
    chosen = sorted(rng.sample(spots, min(count, len(spots))), reverse=True)
    b, used = bytearray(data), []
    for s, e in chosen:
        t = rng.choice(HOSTILE_TOKENS)
        used.append(t.decode())
        b[s:e] = t
    return bytes(b), used


# --------------------------------------------------------------------------------------------
# glTF helpers
# --------------------------------------------------------------------------------------------

def u32(b, at):
    return struct.unpack_from('<I', b, at)[0]


def data_uri(b):
    return 'data:application/octet-stream;base64,' + base64.b64encode(b).decode()


def gltf_read(path):
    data = open(path, 'rb').read()
    base = os.path.dirname(path)
    if data[:4] == b'glTF':
        jl = u32(data, 12)
        doc = json.loads(data[20:20 + jl])
        at = 20 + jl
        binchunk = data[at + 8:at + 8 + u32(data, at)] if at + 8 <= len(data) else None
        kind = 'glb'
    else:
        doc, binchunk, kind = json.loads(data), None, 'gltf'
    bufs = []
    for b in doc.get('buffers', []):
        uri = b.get('uri')
        if uri is None:
            bufs.append(bytearray(binchunk))
        elif uri.startswith('data:'):
            bufs.append(bytearray(base64.b64decode(uri.split(',', 1)[1])))
        else:
            bufs.append(bytearray(open(os.path.join(base, uri), 'rb').read()))
    return doc, bufs, kind


def gltf_bytes(doc, bufs, kind, raw=None, keep_uris=()):
    """Serialises a document with buffers embedded (data URIs; buffer 0 as the BIN chunk of a
    GLB). `raw` maps placeholder strings to raw bytes spliced into the JSON text."""
    doc = copy.deepcopy(doc)
    binchunk = None
    for i, b in enumerate(doc.get('buffers', [])):
        if i in keep_uris or bufs is None or i >= len(bufs) or bufs[i] is None:
            continue
        if kind == 'glb' and i == 0:
            b.pop('uri', None)
            binchunk = bytes(bufs[0])
        else:
            b['uri'] = data_uri(bytes(bufs[i]))
    text = json.dumps(doc, separators=(',', ':')).encode()
    for k, v in (raw or {}).items():
        text = text.replace(json.dumps(k).encode(), v)
    if kind == 'gltf':
        return text
    return glb_pack(text, binchunk)


def glb_pack(jsontext, binchunk=None, header_len=None, json_len=None, bin_len=None):
    j = jsontext + b' ' * (-len(jsontext) % 4)
    out = struct.pack('<II', len(j) if json_len is None else json_len, 0x4E4F534A) + j
    if binchunk is not None:
        bb = binchunk + b'\0' * (-len(binchunk) % 4)
        out += struct.pack('<II', len(bb) if bin_len is None else bin_len, 0x004E4942) + bb
    total = 12 + len(out)
    return struct.pack('<4sII', b'glTF', 2, total if header_len is None else header_len) + out


COMP = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4, 'MAT2': 4, 'MAT3': 9, 'MAT4': 16}
CSIZE = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
CFMT = {5120: 'b', 5121: 'B', 5122: 'h', 5123: 'H', 5125: 'I', 5126: 'f'}


def acc_elems(doc, ai):
    """(buffer index, byte offsets of every component, struct format) of accessor ai."""
    a = doc['accessors'][ai]
    bv = doc['bufferViews'][a['bufferView']]
    nc, cs = COMP[a['type']], CSIZE[a['componentType']]
    stride = bv.get('byteStride') or nc * cs
    base = bv.get('byteOffset', 0) + a.get('byteOffset', 0)
    offs = [base + i * stride + c * cs for i in range(a['count']) for c in range(nc)]
    return bv['buffer'], offs, '<' + CFMT[a['componentType']]


def set_components(doc, bufs, ai, values, which=None):
    """Writes values (cycled) into accessor ai's components (all, or the indices `which`)."""
    bi, offs, fmt = acc_elems(doc, ai)
    sel = offs if which is None else [offs[k] for k in which if k < len(offs)]
    for k, o in enumerate(sel):
        v = values[k % len(values)]
        if fmt == '<f' and math.isfinite(v) and abs(v) > 3.4028234663852886e38:
            v = math.copysign(math.inf, v)  # what a float32 writer stores for an overflowing value
        struct.pack_into(fmt, bufs[bi], o, v)


def roles(doc):
    """Accessor indices by role in the first primitive / animation / skin."""
    r = {}
    for m in doc.get('meshes', []):
        for p in m.get('primitives', []):
            if 'POSITION' in p.get('attributes', {}) and 'position' not in r:
                r['position'] = p['attributes']['POSITION']
            if 'indices' in p and 'indices' not in r:
                r['indices'] = p['indices']
            if 'JOINTS_0' in p.get('attributes', {}) and 'joints' not in r:
                r['joints'] = p['attributes']['JOINTS_0']
                r['weights'] = p['attributes'].get('WEIGHTS_0')
            if p.get('targets') and 'morph' not in r:
                r['morph'] = p['targets'][0].get('POSITION')
    for an in doc.get('animations', [])[:1]:
        if an.get('samplers'):
            r['anim_input'] = an['samplers'][0]['input']
            r['anim_output'] = an['samplers'][0]['output']
    for s in doc.get('skins', [])[:1]:
        if 'inverseBindMatrices' in s:
            r['ibm'] = s['inverseBindMatrices']
    return {k: v for k, v in r.items() if v is not None}


def nested(depth, kind):
    if kind == '[':
        return b'[' * depth + b']' * depth
    return b'{"a":' * depth + b'1' + b'}' * depth


def tri_model(anim=True, sparse=False):
    """A one-triangle glTF (positions, ushort indices, a translation clip) and its buffer."""
    pos = struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0)
    idx = struct.pack('<3H', 0, 1, 2) + b'\0\0'
    buf = pos + idx
    doc = {'asset': {'version': '2.0', 'generator': 'hostile_inputs.py'}, 'scene': 0, 'scenes': [{'nodes': [0]}],
           'nodes': [{'mesh': 0, 'name': 'Tri'}], 'meshes': [{'primitives': [{'attributes': {'POSITION': 0}, 'indices': 1}]}],
           'bufferViews': [{'buffer': 0, 'byteOffset': 0, 'byteLength': 36, 'target': 34962},
                           {'buffer': 0, 'byteOffset': 36, 'byteLength': 6, 'target': 34963}],
           'accessors': [{'bufferView': 0, 'componentType': 5126, 'count': 3, 'type': 'VEC3', 'min': [0, 0, 0], 'max': [1, 1, 0]},
                         {'bufferView': 1, 'componentType': 5123, 'count': 3, 'type': 'SCALAR'}]}
    if anim:
        times = struct.pack('<2f', 0, 1)
        trans = struct.pack('<6f', 0, 0, 0, 1, 0, 0)
        doc['bufferViews'] += [{'buffer': 0, 'byteOffset': len(buf), 'byteLength': 8},
                               {'buffer': 0, 'byteOffset': len(buf) + 8, 'byteLength': 24}]
        buf += times + trans
        doc['accessors'] += [{'bufferView': 2, 'componentType': 5126, 'count': 2, 'type': 'SCALAR', 'min': [0], 'max': [1]},
                             {'bufferView': 3, 'componentType': 5126, 'count': 2, 'type': 'VEC3'}]
        doc['animations'] = [{'name': 'Slide', 'samplers': [{'input': 2, 'output': 3, 'interpolation': 'LINEAR'}],
                              'channels': [{'sampler': 0, 'target': {'node': 0, 'path': 'translation'}}]}]
    if sparse:
        at = len(buf)
        buf += struct.pack('<H', 2) + b'\0\0' + struct.pack('<3f', 0, 2, 0)
        nv = len(doc['bufferViews'])
        doc['bufferViews'] += [{'buffer': 0, 'byteOffset': at, 'byteLength': 2},
                               {'buffer': 0, 'byteOffset': at + 4, 'byteLength': 12}]
        doc['accessors'][0]['sparse'] = {'count': 1, 'indices': {'bufferView': nv, 'byteOffset': 0, 'componentType': 5123},
                                         'values': {'bufferView': nv + 1, 'byteOffset': 0}}
        doc['accessors'][0]['max'] = [1, 2, 0]
    doc['buffers'] = [{'byteLength': len(buf)}]
    return doc, [bytearray(buf)]


CUBE_V = [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1), (-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]
CUBE_F = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (3, 7, 6), (3, 6, 2), (0, 4, 7), (0, 7, 3),
          (1, 2, 6), (1, 6, 5)]
OCTA_V = [(0.5, 0, 0), (-0.5, 0, 0), (0, 0.5, 0), (0, -0.5, 0), (0, 0, 0.5), (0, 0, -0.5)]
OCTA_F = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]


def cage_rig_model():
    """An octahedron bound (extras.animkit_cage) to a cube cage, as `animkit cage --out RIG` writes."""
    buf = bytearray()
    doc = {'asset': {'version': '2.0'}, 'scene': 0, 'scenes': [{'nodes': [0, 1]}], 'bufferViews': [], 'accessors': [],
           'meshes': []}

    def add_mesh(vs, fs, name):
        pa = len(buf)
        for v in vs:
            buf.extend(struct.pack('<3f', *v))
        ia = len(buf)
        for f in fs:
            buf.extend(struct.pack('<3H', *f))
        while len(buf) % 4:
            buf.append(0)
        nv = len(doc['bufferViews'])
        doc['bufferViews'] += [{'buffer': 0, 'byteOffset': pa, 'byteLength': 12 * len(vs)},
                               {'buffer': 0, 'byteOffset': ia, 'byteLength': 6 * len(fs)}]
        na = len(doc['accessors'])
        doc['accessors'] += [{'bufferView': nv, 'componentType': 5126, 'count': len(vs), 'type': 'VEC3',
                              'min': [min(v[k] for v in vs) for k in range(3)], 'max': [max(v[k] for v in vs) for k in range(3)]},
                             {'bufferView': nv + 1, 'componentType': 5123, 'count': 3 * len(fs), 'type': 'SCALAR'}]
        doc['meshes'].append({'name': name, 'primitives': [{'attributes': {'POSITION': na}, 'indices': na + 1}]})

    add_mesh(OCTA_V, OCTA_F, 'inner')
    add_mesh(CUBE_V, CUBE_F, 'cage')
    doc['nodes'] = [{'name': 'Inner', 'mesh': 0, 'extras': {'animkit_cage': {'cage': 1, 'method': 'mvc'}}},
                    {'name': 'Cage', 'mesh': 1}]
    doc['buffers'] = [{'byteLength': len(buf)}]
    return doc, [buf]


def chain_gltf(n, flat=False):
    nodes = []
    for i in range(n):
        nd = {'name': 'n%d' % i, 'translation': [0, 0.01, 0]}
        if not flat and i + 1 < n:
            nd['children'] = [i + 1]
        nodes.append(nd)
    doc = {'asset': {'version': '2.0'}, 'scene': 0, 'scenes': [{'nodes': list(range(n)) if flat else [0]}], 'nodes': nodes}
    return json.dumps(doc, separators=(',', ':')).encode()


# --------------------------------------------------------------------------------------------
# C3D / TRC / BVH / OSIM / OBJ helpers
# --------------------------------------------------------------------------------------------

def read_trc_table(path):
    lines = open(path, 'rb').read().decode().splitlines()
    names = [c for c in lines[3].split('\t')[2::3] if c.strip()]
    rows = []
    for ln in lines[5:]:
        cells = ln.split('\t')
        if len(cells) < 2 + 3 * len(names) or not cells[0].strip():
            continue
        rows.append([float(x) for x in cells[2:2 + 3 * len(names)]])
    return names, rows


def trc_bytes(names, rows, rate=120.0, units='mm', num_frames=None, num_markers=None, data_rate=None, name_bytes=None):
    nf = len(rows) if num_frames is None else num_frames
    nm = len(names) if num_markers is None else num_markers
    dr = ('%g' % rate) if data_rate is None else data_rate
    out = [b'PathFileType\t4\t(X/Y/Z)\thostile.trc',
           b'DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames',
           b'\t'.join([dr.encode() if isinstance(dr, str) else dr, ('%g' % rate).encode(), str(nf).encode(), str(nm).encode(),
                       units.encode() if isinstance(units, str) else units, ('%g' % rate).encode(), b'1', str(nf).encode()])]
    nb = name_bytes or [n.encode() for n in names]
    out.append(b'Frame#\tTime\t' + b''.join(n + b'\t\t\t' for n in nb))
    out.append(b'\t\t' + b''.join(('X%d\tY%d\tZ%d\t' % (i + 1, i + 1, i + 1)).encode() for i in range(len(names))))
    out.append(b'')
    for f, r in enumerate(rows):
        out.append(('%d\t%.9g\t' % (f + 1, f / rate)).encode() + b'\t'.join(
            x if isinstance(x, bytes) else ('%.9g' % x).encode() for x in r) + b'\t')
    return b'\n'.join(out) + b'\n'


def c3d_build(labels, frames, rate=120.0, units=b'mm', use_float=True, int_scale=0.1, header=None, params=None,
              extra=None, param_blocks=None, data_start=None, drop=(), label_bytes=None):
    """An Intel-format C3D: group POINT with USED, SCALE, RATE, FRAMES, DATA_START, UNITS and
    LABELS; `frames` is a list of per-frame lists of (x, y, z) or None (missing).
    header: {field: value} overrides; params: {NAME: (type, dims, payload bytes)} overrides;
    extra: more (group id, NAME, type, dims, payload) records; drop: parameter names left out."""
    npts = len(labels)
    lab_len = max([len(l) for l in (label_bytes or [x.encode() for x in labels])] + [4])
    lbytes = b''.join(l.ljust(lab_len) for l in (label_bytes or [x.encode() for x in labels]))
    scale = -1.0 if use_float else int_scale
    pv = {
        'USED': (2, [], struct.pack('<h', npts)),
        'SCALE': (4, [], struct.pack('<f', scale)),
        'RATE': (4, [], struct.pack('<f', rate)),
        'FRAMES': (2, [], struct.pack('<h', len(frames))),
        'DATA_START': (2, [], struct.pack('<h', 0)),
        'UNITS': (-1, [len(units)], units),
        'LABELS': (-1, [lab_len, npts], lbytes),
    }
    for k, v in (params or {}).items():
        pv[k] = v
    def group(gid, name):
        return bytes([len(name)]) + struct.pack('<b', -gid) + name, b'\0'

    def param(gid, name, ptype, dims, payload):
        return bytes([len(name)]) + struct.pack('<b', gid) + name, struct.pack('<bB', ptype, len(dims)) + bytes(dims) + payload + b'\0'

    def section(dstart_value):
        if 'DATA_START' not in (params or {}):
            pv['DATA_START'] = (2, [], struct.pack('<h', dstart_value))
        recs = [group(1, b'POINT')]
        for k, (t, d, p) in pv.items():
            if k not in drop:
                recs.append(param(1, k.encode(), t, d, p))
        for gid, name, t, d, p in (extra or []):
            recs.append(group(-gid, name) if gid < 0 else param(gid, name, t, d, p))
        body = b''
        for i, (head, rest) in enumerate(recs):
            nxt = 0 if i == len(recs) - 1 else 2 + len(rest)
            body += head + struct.pack('<h', nxt) + rest
        nblocks = param_blocks if param_blocks is not None else (4 + len(body) + 511) // 512
        psec = bytes([1, 0x50, nblocks & 0xFF, 84]) + body
        return psec + b'\0' * (-len(psec) % 512)

    psec = section(0)
    dstart = 2 + (len(psec) // 512) if data_start is None else data_start
    psec = section(dstart)
    hdr = bytearray(512)
    h = {'param_block': 2, 'points': npts, 'analog': 0, 'first': 1, 'last': len(frames), 'gap': 0, 'scale': scale,
         'data_start': dstart, 'analog_rate': 0, 'rate': rate, 'magic': 0x50}
    h.update(header or {})
    hdr[0] = h['param_block'] & 0xFF
    hdr[1] = h['magic'] & 0xFF
    struct.pack_into('<H', hdr, 2, h['points'] & 0xFFFF)
    struct.pack_into('<H', hdr, 4, h['analog'] & 0xFFFF)
    struct.pack_into('<H', hdr, 6, h['first'] & 0xFFFF)
    struct.pack_into('<H', hdr, 8, h['last'] & 0xFFFF)
    struct.pack_into('<H', hdr, 10, h['gap'] & 0xFFFF)
    struct.pack_into('<f', hdr, 12, h['scale'])
    struct.pack_into('<H', hdr, 16, h['data_start'] & 0xFFFF)
    struct.pack_into('<H', hdr, 18, h['analog_rate'] & 0xFFFF)
    struct.pack_into('<f', hdr, 20, h['rate'])
    data = bytearray()
    for fr in frames:
        for p in fr:
            if use_float:
                data += struct.pack('<4f', *(p if p is not None else (0, 0, 0)), 0.0 if p is not None else -1.0)
            else:
                if p is None:
                    data += struct.pack('<4h', 0, 0, 0, -1)
                else:
                    data += struct.pack('<4h', *[max(-32768, min(32767, int(round(c / int_scale)))) for c in p], 0)
    data += b'\0' * (-len(data) % 512)
    return bytes(hdr) + psec + bytes(data)


def bvh_truncate_frames(text, n):
    head, motion = text.split(b'MOTION', 1)
    lines = motion.strip().split(b'\n')
    frames = [l for l in lines[2:] if l.strip()][:n]
    return head + b'MOTION\nFrames: %d\n' % n + lines[1].strip() + b'\n' + b'\n'.join(frames) + b'\n'


def bvh_chain(depth, frames=1):
    out = [b'HIERARCHY', b'ROOT j0', b'{', b'OFFSET 0 0 0', b'CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation']
    for i in range(1, depth):
        out += [b'JOINT j%d' % i, b'{', b'OFFSET 0 1 0', b'CHANNELS 3 Zrotation Xrotation Yrotation']
    out += [b'}'] * depth
    nch = 6 + 3 * (depth - 1)
    out += [b'MOTION', b'Frames: %d' % frames, b'Frame Time: 0.033333']
    line = b' '.join([b'0'] * nch)
    out += [line] * frames
    return b'\n'.join(out) + b'\n'


def bvh_roots(n, under_one_root=False):
    out = [b'HIERARCHY']
    if under_one_root:
        out += [b'ROOT hub', b'{', b'OFFSET 0 0 0', b'CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation']
        for i in range(n):
            out += [b'JOINT j%d' % i, b'{', b'OFFSET 0 1 0', b'CHANNELS 3 Zrotation Xrotation Yrotation', b'}']
        out += [b'}']
        nch = 6 + 3 * n
    else:
        for i in range(n):
            out += [b'ROOT r%d' % i, b'{', b'OFFSET 0 0 0', b'CHANNELS 3 Zrotation Xrotation Yrotation', b'}']
        nch = 3 * n
    out += [b'MOTION', b'Frames: 1', b'Frame Time: 0.033333', b' '.join([b'0'] * nch)]
    return b'\n'.join(out) + b'\n'


def amc_truncate_frames(text, n):
    """The header and the first n frames of an AMC (a frame starts at a line holding only its number)."""
    lines = text.split(b'\n')
    seen = 0
    for i, l in enumerate(lines):
        if l.strip().isdigit():
            seen += 1
            if seen > n:
                return b'\n'.join(lines[:i]) + b'\n'
    return text


def asf_chain(n, flat=False, name=lambda i: b'b%d' % i):
    """An ASF of n bones with three rotation dof each: a chain from the root, or all on the root."""
    out = [b':version 1.10', b':units', b'  length 0.45', b'  angle deg', b':root', b'  order TX TY TZ RX RY RZ', b'  axis XYZ',
           b'  position 0 0 0', b'  orientation 0 0 0', b':bonedata']
    for i in range(n):
        out += [b'  begin', b'    id %d' % (i + 1), b'    name ' + name(i), b'    direction 0 1 0', b'    length 1',
                b'    axis 0 0 20 XYZ', b'    dof rx ry rz', b'    limits (-inf inf)', b'           (-90 90)', b'           (0 10)', b'  end']
    out += [b':hierarchy', b'  begin']
    if flat:
        out.append(b'  root ' + b' '.join(name(i) for i in range(n)))
    else:
        out += [b'  root ' + name(0)] + [b'  ' + name(i - 1) + b' ' + name(i) for i in range(1, n)]
    return b'\n'.join(out + [b'  end']) + b'\n'


def amc_frames(bones, frames, name=lambda i: b'b%d' % i):
    """An AMC for asf_chain(bones): every frame lists the root and every bone."""
    out = [b':FULLY-SPECIFIED', b':DEGREES']
    for f in range(frames):
        out += [b'%d' % (f + 1), b'root 0 %d 0 0 0 0' % f] + [name(i) + b' 1 2 3' for i in range(bones)]
    return b'\n'.join(out) + b'\n'


def obj_bytes(vs, fs, extra=b''):
    s = b''.join(b'v %r %r %r\n' % tuple(float(c) for c in v) for v in vs)
    s += b''.join(b'f %d %d %d\n' % tuple(i + 1 for i in f) for f in fs)
    return s + extra


def osim_small(markers=True, extra_bodies=b'', extra_joints=b'', extra_markers=b'', body_name=b'upper', marker_name=b'm_upper'):
    """A three-body OpenSim 4 model: ground -> pelvis (free) -> upper -> lower, a marker on each."""
    def body(n):
        return b'<Body name="%s"><mass>1</mass></Body>\n' % n

    def joint(n, parent, child, ty=b'0 0.5 0'):
        return (b'<WeldJoint name="%s"><socket_parent_frame>%s_offset</socket_parent_frame>'
                b'<socket_child_frame>%s_offset</socket_child_frame><frames>'
                b'<PhysicalOffsetFrame name="%s_offset"><socket_parent>%s</socket_parent><translation>%s</translation>'
                b'<orientation>0 0 0</orientation></PhysicalOffsetFrame>'
                b'<PhysicalOffsetFrame name="%s_offset"><socket_parent>%s</socket_parent><translation>0 0 0</translation>'
                b'<orientation>0 0 0</orientation></PhysicalOffsetFrame></frames></WeldJoint>\n') % (
            n, n + b'_p', n + b'_c', n + b'_p', parent, ty, n + b'_c', child)

    def marker(n, b, loc=b'0 0.1 0'):
        return b'<Marker name="%s"><socket_parent_frame>/bodyset/%s</socket_parent_frame><location>%s</location></Marker>\n' % (n, b, loc)

    bodies = body(b'pelvis') + body(body_name) + body(b'lower') + extra_bodies
    joints = (joint(b'root', b'/ground', b'/bodyset/pelvis', b'0 1 0') + joint(b'hip', b'/bodyset/pelvis', b'/bodyset/' + body_name)
              + joint(b'knee', b'/bodyset/' + body_name, b'/bodyset/lower') + extra_joints)
    mk = (marker(b'm_pelvis', b'pelvis') + marker(marker_name, body_name) + marker(b'm_lower', b'lower') + extra_markers) if markers else b''
    return (b'<?xml version="1.0" encoding="UTF-8" ?>\n<OpenSimDocument Version="40000">\n<Model name="small">\n'
            b'<BodySet name="bodyset"><objects>\n' + bodies + b'</objects></BodySet>\n'
            b'<JointSet name="jointset"><objects>\n' + joints + b'</objects></JointSet>\n'
            b'<MarkerSet name="markerset"><objects>\n' + mk + b'</objects></MarkerSet>\n'
            b'</Model>\n</OpenSimDocument>\n')


def osim_chain(n, reverse):
    bodies = b''.join(b'<Body name="b%d"><mass>1</mass></Body>\n' % i for i in range(n))
    js = []
    for i in range(n):
        parent = b'/ground' if i == 0 else b'/bodyset/b%d' % (i - 1)
        js.append(b'<PinJoint name="j%d"><socket_parent_frame>%s</socket_parent_frame>'
                  b'<socket_child_frame>/bodyset/b%d</socket_child_frame></PinJoint>\n' % (i, parent, i))
    if reverse:
        js.reverse()
    return (b'<?xml version="1.0"?>\n<OpenSimDocument Version="40000"><Model name="chain"><BodySet><objects>\n' + bodies +
            b'</objects></BodySet><JointSet><objects>\n' + b''.join(js) + b'</objects></JointSet></Model></OpenSimDocument>\n')


def tasks_xml(names_weights, extra=b''):
    body = b''.join(b'<IKMarkerTask name="%s"><apply>true</apply><weight>%s</weight></IKMarkerTask>\n' % (n, w)
                    for n, w in names_weights)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n<IKTaskSet name="hostile"><objects>\n' + body + extra + b'</objects></IKTaskSet>\n'


# --------------------------------------------------------------------------------------------
# Case generation
# --------------------------------------------------------------------------------------------

def build_cases(data_dir):
    G = os.path.join(data_dir, 'gltf')
    B = os.path.join(data_dir, 'bvh')
    M = os.path.join(data_dir, 'markers')
    OS = os.path.join(M, 'opensim')

    def rd(p):
        return open(p, 'rb').read()

    # ---------------- glTF / GLB ----------------
    gl_verbs_all = [
        verb('info', ['info', '{in}', '--json'], json_out=True),
        verb('pose', ['pose', '{in}', '--time', '0.5', '--json'], json_out=True),
        verb('convert.glb', ['convert', '{in}', '{d}/OUT.glb'], ['OUT.glb']),
        verb('convert.bvh', ['convert', '{in}', '{d}/OUT.bvh'], ['OUT.bvh']),
        verb('render', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '64x48'], ['OUT.png']),
    ]
    # verb subsets: loader-level damage needs only the verbs that load (info, pose); damage
    # that survives loading also goes through the writers and the renderer
    gl_load = gl_verbs_all[:2]
    gl_pose = gl_verbs_all[1:2]
    gl_verbs_fast = gl_verbs_all[1:3]
    gl_post = [gl_verbs_all[1], gl_verbs_all[3], gl_verbs_all[4]]
    gl_cyc = [gl_verbs_all[0], gl_verbs_all[1], gl_verbs_all[3], gl_verbs_all[4]]

    seeds = {}
    for name, path in [('AnimatedTriangle.gltf', 'AnimatedTriangle.gltf'), ('SimpleSkin.gltf', 'SimpleSkin.gltf'),
                       ('RiggedSimple.gltf', 'RiggedSimple.gltf'), ('BoxAnimated.gltf', 'BoxAnimated.gltf'),
                       ('RiggedFigure.glb', 'RiggedFigure.glb'), ('CesiumMan.glb', 'CesiumMan.glb'),
                       ('SimpleMorph.gltf', 'SimpleMorph/SimpleMorph.gltf')]:
        seeds[name] = gltf_read(os.path.join(G, path))
    seeds['Tri.gltf'] = tri_model() + ('gltf',)
    seeds['Tri.glb'] = tri_model() + ('glb',)
    seeds['Sparse.gltf'] = tri_model(sparse=True) + ('gltf',)
    seeds['CageRig.gltf'] = cage_rig_model() + ('gltf',)

    def gl_variant(cls, seed, label, fn, kind='normal', verbs=None):
        """fn(doc, bufs) mutates copies and may return raw splices {placeholder: bytes}."""
        doc0, bufs0, k = seeds[seed]
        ext = '.glb' if k == 'glb' else '.gltf'
        fname = 'in' + ext

        def make():
            doc, bufs = copy.deepcopy(doc0), [bytearray(b) for b in bufs0]
            raw = fn(doc, bufs) if fn else None
            return {fname: gltf_bytes(doc, bufs, k, raw=raw)}
        v = Variant(cls, seed, label, make, fname, kind)
        add(v, verbs or gl_verbs_all)

    def gl_raw_variant(cls, seed, label, blob_fn, verbs=None, ext=None):
        doc0, bufs0, k = seeds[seed]
        fname = 'in' + (ext or ('.glb' if k == 'glb' else '.gltf'))

        def make():
            return {fname: blob_fn(gltf_bytes(doc0, bufs0, k))}
        add(Variant(cls, seed, label, make, fname), verbs or gl_verbs_all)

    # seeds must pass unmodified
    for s in seeds:
        gl_variant('seed', s, '', None, kind='seed')

    # truncations
    for s in ['AnimatedTriangle.gltf', 'SimpleSkin.gltf', 'RiggedFigure.glb', 'Sparse.gltf', 'Tri.glb']:
        blob = gltf_bytes(*seeds[s])
        extra = []
        if blob[:4] == b'glTF':
            jl = u32(blob, 12)
            extra = [8, 12, 16, 20, 20 + jl, 20 + jl + 4, 20 + jl + 8]
        for label, cut in truncations(blob, extra):
            gl_raw_variant('truncate', s, label, lambda b, cut=cut: b[:len(cut)], verbs=gl_pose)

    # random byte flips (JSON text, GLB binary chunk) and digit flips (indices, counts, offsets)
    for s in ['AnimatedTriangle.gltf', 'SimpleSkin.gltf', 'RiggedSimple.gltf', 'BoxAnimated.gltf', 'RiggedFigure.glb',
              'CesiumMan.glb', 'Sparse.gltf', 'CageRig.gltf']:
        blob = gltf_bytes(*seeds[s])
        glb = blob[:4] == b'glTF'
        for k in range(3):
            r = rng_for('flip', s, k)
            n = r.choice([1, 2, 4, 16])
            lo, hi = 0, len(blob)
            where = 'any'
            if glb and k >= 1:
                jl = u32(blob, 12)
                lo, hi, where = (20 + jl + 8, len(blob), 'bin') if k == 1 else (20, 20 + jl, 'json')
            gl_raw_variant('byteflip', s, '%s%d.n%d' % (where, k, n),
                           lambda b, r=r, n=n, lo=lo, hi=hi: flip_bytes(b, r, n, lo, hi), verbs=gl_verbs_fast)
        if not glb:
            for k in range(3):
                r = rng_for('digit', s, k)
                n = [1, 3, 8][k]
                gl_raw_variant('digitflip', s, 'k%d.n%d' % (k, n), lambda b, r=r, n=n: digit_flips(b, r, n), verbs=gl_cyc[:3])

    # huge declared counts
    COUNTS = [('1e8', 100000000), ('2^27', 1 << 27), ('2^31', 1 << 31), ('2^32+3', (1 << 32) + 3), ('2^64-1', (1 << 64) - 1)]
    for s in ['SimpleSkin.gltf', 'RiggedFigure.glb', 'AnimatedTriangle.gltf']:
        rl = roles(seeds[s][0])
        for role in ['position', 'indices', 'anim_input', 'anim_output', 'ibm', 'joints']:
            if role not in rl:
                continue
            for cl, cv in COUNTS:
                if (s != 'SimpleSkin.gltf' or role != 'position') and cl not in ('2^27', '2^64-1'):
                    continue

                def f(doc, bufs, ai=rl[role], cv=cv):
                    doc['accessors'][ai]['count'] = cv
                gl_variant('hugecount', s, 'accessor.%s.count=%s' % (role, cl), f, verbs=gl_pose)
        for cl, cv in [('2^31', 1 << 31), ('2^32+4', (1 << 32) + 4), ('2^64-16', HUGE_OFFSET)]:
            def f(doc, bufs, cv=cv, ai=rl['position']):
                doc['bufferViews'][doc['accessors'][ai]['bufferView']]['byteLength'] = cv
            gl_variant('hugecount', s, 'bufferView.position.byteLength=%s' % cl, f, verbs=gl_pose)

            def f(doc, bufs, cv=cv):
                doc['buffers'][0]['byteLength'] = cv
            gl_variant('hugecount', s, 'buffers[0].byteLength=%s' % cl, f, verbs=gl_pose)
        for st in [252, 1 << 31]:
            def f(doc, bufs, st=st, ai=rl['position']):
                doc['bufferViews'][doc['accessors'][ai]['bufferView']]['byteStride'] = st
            gl_variant('hugecount', s, 'bufferView.position.byteStride=%d' % st, f, verbs=gl_pose)
    for cl, cv in [('1e8', 100000000), ('2^31', 1 << 31), ('2^32+1', (1 << 32) + 1), ('4', 4)]:
        def f(doc, bufs, cv=cv):
            doc['accessors'][0]['sparse']['count'] = cv
        gl_variant('hugecount', 'Sparse.gltf', 'sparse.count=%s' % cl, f, verbs=gl_pose)

        def f(doc, bufs, cv=cv):
            doc['accessors'][0]['count'] = cv
        gl_variant('hugecount', 'Sparse.gltf', 'accessor.count=%s(sparse)' % cl, f, verbs=gl_pose)

    # offsets near 2^64
    OFFS = [('2^64-16', HUGE_OFFSET), ('2^63', 1 << 63), ('2^32', 1 << 32), ('-16', -16)]
    for s in ['SimpleSkin.gltf', 'RiggedFigure.glb', 'Tri.gltf']:
        rl = roles(seeds[s][0])
        for role in ['position', 'anim_input', 'ibm', 'indices']:
            if role not in rl:
                continue
            for ol, ov in OFFS:
                if s == 'RiggedFigure.glb' and ol != '2^64-16':
                    continue

                def f(doc, bufs, ov=ov, ai=rl[role]):
                    doc['accessors'][ai]['byteOffset'] = ov
                gl_variant('offset64', s, 'accessor.%s.byteOffset=%s' % (role, ol), f, verbs=gl_pose)
        for ol, ov in OFFS[:3]:
            def f(doc, bufs, ov=ov, ai=rl['position']):
                doc['bufferViews'][doc['accessors'][ai]['bufferView']]['byteOffset'] = ov
            gl_variant('offset64', s, 'bufferView.position.byteOffset=%s' % ol, f, verbs=gl_pose)

            def f(doc, bufs, ov=ov, ai=rl['position']):
                bv = doc['bufferViews'][doc['accessors'][ai]['bufferView']]
                bv['byteOffset'] = ov
                bv['byteLength'] = (1 << 64) - ov + 36 if ov < (1 << 64) else 36
            gl_variant('offset64', s, 'bufferView.position.byteOffset+byteLength-wrap=%s' % ol, f, verbs=gl_pose)
    for part in ['indices', 'values']:
        for ol, ov in OFFS:
            def f(doc, bufs, ov=ov, part=part):
                doc['accessors'][0]['sparse'][part]['byteOffset'] = ov
            gl_variant('offset64', 'Sparse.gltf', 'sparse.%s.byteOffset=%s' % (part, ol), f, verbs=gl_pose)

            def f(doc, bufs, ov=ov, part=part):
                sp = doc['accessors'][0]['sparse'][part]
                doc['bufferViews'][sp['bufferView']]['byteOffset'] = ov
            gl_variant('offset64', 'Sparse.gltf', 'sparse.%s.bufferView.byteOffset=%s' % (part, ol), f, verbs=gl_pose)

    # sparse index pointing far outside the accessor
    for iv in [3, 0xFFFF]:
        def f(doc, bufs, iv=iv):
            sp = doc['accessors'][0]['sparse']['indices']
            bv = doc['bufferViews'][sp['bufferView']]
            struct.pack_into('<H', bufs[0], bv['byteOffset'], iv)
        gl_variant('offset64', 'Sparse.gltf', 'sparse.index=%d' % iv, f, verbs=gl_pose)

    # GLB container lengths
    for s in ['RiggedFigure.glb', 'Tri.glb', 'CesiumMan.glb']:
        doc, bufs, k = seeds[s]
        jtext = json.dumps({**doc, 'buffers': [{'byteLength': len(bufs[0])}]}, separators=(',', ':')).encode()
        binc = bytes(bufs[0])
        cases = [('header.length=0xFFFFFFF0', dict(header_len=0xFFFFFFF0)), ('json.length=0xFFFFFFF0', dict(json_len=0xFFFFFFF0)),
                 ('bin.length=0xFFFFFFF0', dict(bin_len=0xFFFFFFF0)), ('json.length=0', dict(json_len=0)),
                 ('json.length=len+1', dict(json_len=len(jtext) + (-len(jtext) % 4) + 1)),
                 ('bin.length=len+4', dict(bin_len=len(binc) + (-len(binc) % 4) + 4)), ('header.length=12', dict(header_len=12)),
                 ('header.length=20', dict(header_len=20)), ('bin.length=0', dict(bin_len=0))]
        if s != 'CesiumMan.glb' or True:
            for label, kw in cases:
                if s == 'CesiumMan.glb' and label not in ('bin.length=0xFFFFFFF0', 'json.length=0xFFFFFFF0', 'bin.length=len+4'):
                    continue
                add(Variant('glbchunk', s, label, lambda jt=jtext, bc=binc, kw=kw: {'in.glb': glb_pack(jt, bc, **kw)}, 'in.glb'),
                    gl_pose)
        if s == 'Tri.glb':
            extra = [('third-chunk.length=0xFFFFFFF0', lambda jt=jtext, bc=binc: (lambda b: b[:8] + struct.pack('<I', len(b) + 8) + b[12:]
                                                                                      + struct.pack('<II', 0xFFFFFFF0, 0x12345678))(glb_pack(jt, bc))),
                     ('version=1', lambda jt=jtext, bc=binc: glb_pack(jt, bc)[:4] + struct.pack('<I', 1) + glb_pack(jt, bc)[8:]),
                     ('version=0xFFFFFFFF', lambda jt=jtext, bc=binc: glb_pack(jt, bc)[:4] + struct.pack('<I', 0xFFFFFFFF) + glb_pack(jt, bc)[8:]),
                     ('bin-chunk-type=JSON', lambda jt=jtext, bc=binc: (lambda b: b[:20 + len(jt) + (-len(jt) % 4) + 4] + struct.pack('<I', 0x4E4F534A)
                                                                              + b[20 + len(jt) + (-len(jt) % 4) + 8:])(glb_pack(jt, bc))),
                     ('json-chunk-type=BIN', lambda jt=jtext, bc=binc: (lambda b: b[:16] + struct.pack('<I', 0x004E4942) + b[20:])(glb_pack(jt, bc))),
                     ('trailing-garbage', lambda jt=jtext, bc=binc: glb_pack(jt, bc) + b'\xff' * 13),
                     ('only-magic', lambda jt=jtext, bc=binc: b'glTF'),
                     ('header-only', lambda jt=jtext, bc=binc: glb_pack(jt, bc)[:12])]
            for label, fn in extra:
                add(Variant('glbchunk', s, label, lambda fn=fn: {'in.glb': fn()}, 'in.glb'), gl_pose)

    # deep nesting
    for s in ['AnimatedTriangle.gltf', 'RiggedFigure.glb']:
        for where in ['asset.extras', 'nodes[0].extras', 'top-level', 'extensions', 'accessors']:
            for kind in ['[', '{']:
                def f(doc, bufs, where=where, kind=kind):
                    ph = '@@DEEP@@'
                    if where == 'asset.extras':
                        doc['asset']['extras'] = ph
                    elif where == 'nodes[0].extras':
                        doc['nodes'][0]['extras'] = ph
                    elif where == 'top-level':
                        doc['x_hostile'] = ph
                    elif where == 'extensions':
                        doc['extensions'] = {'EXT_hostile': ph}
                        doc['extensionsUsed'] = ['EXT_hostile']
                    else:
                        doc['accessors'] = ph
                    return {ph: nested(20000, kind)}
                gl_variant('deepnest', s, '%s%s20000' % (where, kind), f, verbs=gl_verbs_fast)

    # spring bones and node constraints (VRMC_springBone, VRMC_node_constraint): SimpleSkin's
    # joints are nodes 1 -> 2; every malformed part is exit 1 naming the JSON path
    def springs(doc, what):
        good = {'specVersion': '1.0',
                'colliders': [{'node': 0, 'shape': {'sphere': {'offset': [0, 0.5, 0], 'radius': 0.2}}}],
                'colliderGroups': [{'colliders': [0]}],
                'springs': [{'joints': [{'node': 1}, {'node': 2}], 'colliderGroups': [0]}]}
        e = copy.deepcopy(good)
        ph = None
        if what == 'reversed-chain':
            e['springs'][0]['joints'] = [{'node': 2}, {'node': 1}]
        elif what == 'node=2^40':
            e['springs'][0]['joints'][1]['node'] = 1 << 40
        elif what == 'node=-1':
            e['colliders'][0]['node'] = -1
        elif what == 'radius=0':
            e['colliders'][0]['shape']['sphere']['radius'] = 0
        elif what == 'radius=1e39':
            e['colliders'][0]['shape']['sphere']['radius'] = 1e39
        elif what == 'drag=2':
            e['springs'][0]['joints'][0]['dragForce'] = 2
        elif what == 'stiffness-string':
            e['springs'][0]['joints'][0]['stiffness'] = 'stiff'
        elif what == 'gravity-dir-2':
            e['springs'][0]['joints'][0]['gravityDir'] = [0, -1]
        elif what == 'group=7':
            e['springs'][0]['colliderGroups'] = [7]
        elif what == 'center-below':
            e['springs'][0]['center'] = 2
        elif what == 'twice':
            e['springs'].append(copy.deepcopy(e['springs'][0]))
        elif what == 'both-shapes':
            e['colliders'][0]['shape']['capsule'] = {'radius': 1}
        elif what == 'springs-object':
            e['springs'] = {'joints': []}
        elif what == 'many-joints':  # a long list of the same node: refused at the second
            e['springs'][0]['joints'] = [{'node': 1}] * 200000
        elif what == 'deep':
            ph = '"@@SPRINGDEEP@@"'
            e['springs'][0]['joints'][0]['gravityDir'] = ph
        elif what == 'many-springs':  # 20 000 two-node chains under one node: linear, not quadratic
            n = len(doc['nodes'])
            kids = []
            for k in range(20000):
                doc['nodes'].append({'name': 'a%d' % k, 'children': [n + 2 * k + 1], 'translation': [0, 0, 0.01]})
                doc['nodes'].append({'name': 'b%d' % k, 'translation': [0, -0.1, 0]})
                kids.append(n + 2 * k)
            doc['nodes'][2].setdefault('children', []).extend(kids)
            e['springs'] = [{'joints': [{'node': n + 2 * k, 'gravityPower': 1}, {'node': n + 2 * k + 1}]} for k in range(20000)]
        elif what == 'constraint-cycle':
            doc['nodes'][1].setdefault('extensions', {})['VRMC_node_constraint'] = {
                'specVersion': '1.0', 'constraint': {'rotation': {'source': 0}}}
            doc['nodes'][0].setdefault('extensions', {})['VRMC_node_constraint'] = {
                'specVersion': '1.0', 'constraint': {'aim': {'source': 2, 'aimAxis': 'PositiveY'}}}
        elif what == 'constraint-self':
            doc['nodes'][2].setdefault('extensions', {})['VRMC_node_constraint'] = {
                'specVersion': '1.0', 'constraint': {'roll': {'source': 2, 'rollAxis': 'X'}}}
        elif what == 'constraint-axis':
            doc['nodes'][2].setdefault('extensions', {})['VRMC_node_constraint'] = {
                'specVersion': '1.0', 'constraint': {'aim': {'source': 1, 'aimAxis': 'Sideways'}}}
        elif what == 'constraint-weight':
            doc['nodes'][2].setdefault('extensions', {})['VRMC_node_constraint'] = {
                'specVersion': '1.0', 'constraint': {'rotation': {'source': 1, 'weight': -0.5}}}
        doc.setdefault('extensions', {})['VRMC_springBone'] = e
        doc['extensionsUsed'] = ['VRMC_springBone', 'VRMC_node_constraint']
        if ph:
            return {ph: nested(20000, 'array')}
        return None
    gl_variant('springs', 'SimpleSkin.gltf', 'many-springs', lambda doc, bufs: springs(doc, 'many-springs'), kind='seed',
               verbs=gl_load)
    for what in ['reversed-chain', 'node=2^40', 'node=-1', 'radius=0', 'radius=1e39', 'drag=2', 'stiffness-string',
                 'gravity-dir-2', 'group=7', 'center-below', 'twice', 'both-shapes', 'springs-object', 'many-joints',
                 'deep', 'constraint-cycle', 'constraint-self', 'constraint-axis', 'constraint-weight']:
        gl_variant('springs', 'SimpleSkin.gltf', what, lambda doc, bufs, what=what: springs(doc, what), verbs=gl_load)
    # a good spring survives every verb (simulated by pose and render)
    gl_variant('springs', 'SimpleSkin.gltf', 'good', lambda doc, bufs: springs(doc, 'good'), kind='seed')

    # cycles and hostile hierarchies
    def cyc(doc, what):
        nodes = doc['nodes']
        n = len(nodes)
        joints = doc.get('skins', [{}])[0].get('joints', []) if doc.get('skins') else []
        j0 = joints[0] if joints else 0
        leaf = [i for i in range(n) if not nodes[i].get('children')]
        jl = [i for i in joints if not nodes[i].get('children')] or leaf
        if what == 'self-child':
            nodes[j0].setdefault('children', []).append(j0)
        elif what == 'leaf-to-root':
            nodes[jl[-1]].setdefault('children', []).append(j0)
        elif what == 'two-cycle':
            nodes.append({'name': 'c1', 'children': [n + 1]})
            nodes.append({'name': 'c2', 'children': [n]})
            doc['scenes'][0]['nodes'].append(n)
        elif what == 'unreachable-cycle':
            nodes.append({'name': 'c1', 'children': [n + 1]})
            nodes.append({'name': 'c2', 'children': [n]})
        elif what == 'two-parents':
            other = [i for i in range(n) if i != j0 and jl[-1] not in nodes[i].get('children', []) and i != jl[-1]][0]
            nodes[other].setdefault('children', []).append(jl[-1])
        elif what == 'duplicate-child':
            p = [i for i in range(n) if nodes[i].get('children')][0]
            nodes[p]['children'].append(nodes[p]['children'][0])
        elif what == 'scene-lists-child':
            c = [i for i in range(n) if nodes[i].get('children')][0]
            doc['scenes'][0]['nodes'].append(nodes[c]['children'][0])
        elif what == 'child=-1':
            nodes[j0].setdefault('children', []).append(-1)
        elif what == 'child=2^31':
            nodes[j0].setdefault('children', []).append(1 << 31)
        elif what == 'skin-joints-dup':
            doc['skins'][0]['joints'] = joints + [joints[0]]
        elif what == 'skin-skeleton-in-cycle':
            nodes[jl[-1]].setdefault('children', []).append(j0)
            doc['skins'][0]['skeleton'] = jl[-1]
        elif what == 'skin-joint-is-mesh-node':
            mesh_node = [i for i in range(n) if 'skin' in nodes[i]][0]
            doc['skins'][0]['joints'] = [mesh_node] + joints[1:]
        elif what == 'skin-joints-cycle':
            # two joints that are each other's children and a skin over them
            nodes.append({'name': 'ja', 'children': [n + 1]})
            nodes.append({'name': 'jb', 'children': [n]})
            doc['skins'][0]['joints'] = [n, n + 1] + joints[2:]
        elif what == 'scene-node-twice':
            doc['scenes'][0]['nodes'].append(doc['scenes'][0]['nodes'][0])

    for s in ['SimpleSkin.gltf', 'RiggedFigure.glb', 'RiggedSimple.gltf']:
        for what in ['self-child', 'leaf-to-root', 'two-cycle', 'unreachable-cycle', 'two-parents', 'duplicate-child',
                     'scene-lists-child', 'child=-1', 'child=2^31', 'skin-joints-dup', 'skin-skeleton-in-cycle',
                     'skin-joint-is-mesh-node', 'skin-joints-cycle', 'scene-node-twice']:
            if s == 'RiggedSimple.gltf' and what not in ('self-child', 'leaf-to-root', 'skin-skeleton-in-cycle'):
                continue
            if s == 'RiggedFigure.glb' and what not in ('self-child', 'leaf-to-root', 'two-cycle', 'two-parents', 'duplicate-child',
                                                         'skin-joints-dup', 'skin-skeleton-in-cycle', 'skin-joints-cycle'):
                continue
            loadable = what in ('scene-lists-child', 'scene-node-twice', 'unreachable-cycle', 'two-parents', 'duplicate-child',
                                'skin-joint-is-mesh-node')
            gl_variant('cycle', s, what, lambda doc, bufs, what=what: cyc(doc, what),
                       verbs=gl_cyc if loadable else [gl_cyc[1], gl_cyc[2]])
    for what in ['cage=self', 'cage=-1', 'cage=99999', 'cage=2^31', 'mutual', 'method=bogus', 'cage=string', 'cage-node-no-mesh',
                 'cage-is-child-of-bound', 'cage-chain']:
        def f(doc, bufs, what=what):
            ex = doc['nodes'][0]['extras']['animkit_cage']
            if what == 'cage=self':
                ex['cage'] = 0
            elif what == 'cage=-1':
                ex['cage'] = -1
            elif what == 'cage=99999':
                ex['cage'] = 99999
            elif what == 'cage=2^31':
                ex['cage'] = 1 << 31
            elif what == 'mutual':
                doc['nodes'][1]['extras'] = {'animkit_cage': {'cage': 0, 'method': 'mvc'}}
            elif what == 'method=bogus':
                ex['method'] = 'bogus'
            elif what == 'cage=string':
                doc['nodes'][0]['extras']['animkit_cage'] = 'node 1'
            elif what == 'cage-node-no-mesh':
                doc['nodes'].append({'name': 'empty'})
                ex['cage'] = 2
            elif what == 'cage-is-child-of-bound':
                doc['nodes'][0]['children'] = [1]
                doc['scenes'][0]['nodes'] = [0]
            elif what == 'cage-chain':
                # the cage is itself bound to the inner mesh's node: 0 -> 1 -> 0 via a third node
                doc['nodes'].append({'name': 'Cage2', 'mesh': 1, 'extras': {'animkit_cage': {'cage': 0, 'method': 'green'}}})
                doc['scenes'][0]['nodes'].append(2)
                ex['cage'] = 2
        gl_variant('cycle', 'CageRig.gltf', what, f, verbs=[gl_cyc[0], gl_cyc[1], gl_cyc[3]])

    # non-finite and overflowing numbers
    def nf_json(doc, what):
        ph = '@@NF@@'
        n0 = doc['nodes'][-1 if 'skins' in doc else 0]
        if what == 'translation=1e39':
            n0['translation'] = [1e39, 0, 0]
        elif what == 'translation=1e300':
            n0['translation'] = [1e300, 0, 0]
        elif what == 'rotation=1e39':
            n0['rotation'] = [1e39, 0, 0, 1]
        elif what == 'rotation=0000':
            n0['rotation'] = [0, 0, 0, 0]
        elif what == 'scale=1e39':
            n0['scale'] = [1e39, 1, 1]
        elif what == 'scale=0':
            n0['scale'] = [0, 0, 0]
        elif what == 'matrix=3e38':
            for n in doc['nodes']:
                n.pop('translation', None), n.pop('rotation', None), n.pop('scale', None)
                n['matrix'] = [3e38] * 16
        elif what == 'matrix=diag3e38':
            for n in doc['nodes']:
                n.pop('translation', None), n.pop('rotation', None), n.pop('scale', None)
                n['matrix'] = [3e38, 0, 0, 0, 0, 3e38, 0, 0, 0, 0, 3e38, 0, 0, 0, 0, 1]
        elif what == 'matrix=1e39':
            n0.pop('translation', None), n0.pop('rotation', None), n0.pop('scale', None)
            n0['matrix'] = [1e39, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
        elif what in ('token=NaN', 'token=Infinity', 'token=-Infinity', 'token=1e400', 'token=-1e400', 'token=nan'):
            n0['translation'] = [ph, 0, 0]
            return {ph: what.split('=', 1)[1].encode()}
        elif what == 'weights=1e39':
            doc['meshes'][0]['weights'] = [1e39] * max(1, len(doc['meshes'][0]['primitives'][0].get('targets', [])))
        elif what == 'accessor.max=1e400':
            doc['accessors'][0]['max'] = [ph] * COMP[doc['accessors'][0]['type']]
            return {ph: b'1e400'}

    def nf_bin(doc, bufs, role, vals):
        rl = roles(doc)
        ai = rl[role]
        a = doc['accessors'][ai]
        if a['componentType'] != 5126:
            return
        set_components(doc, bufs, ai, vals, which=list(range(0, COMP[a['type']] * a['count'], 7)) if len(vals) == 1 else None)

    for s in ['SimpleSkin.gltf', 'AnimatedTriangle.gltf', 'RiggedFigure.glb']:
        for what in ['translation=1e39', 'translation=1e300', 'rotation=1e39', 'rotation=0000', 'scale=1e39', 'scale=0',
                     'matrix=3e38', 'matrix=diag3e38', 'matrix=1e39', 'token=NaN', 'token=Infinity', 'token=-Infinity',
                     'token=1e400', 'token=-1e400', 'accessor.max=1e400']:
            if s == 'RiggedFigure.glb' and what not in ('translation=1e39', 'matrix=3e38', 'matrix=diag3e38', 'token=NaN', 'token=1e400'):
                continue
            if s == 'AnimatedTriangle.gltf' and what not in ('translation=1e39', 'rotation=1e39', 'rotation=0000', 'scale=1e39',
                                                              'matrix=3e38', 'matrix=1e39', 'token=NaN', 'token=1e400'):
                continue
            if s == 'SimpleSkin.gltf' and what in ('rotation=0000', 'matrix=1e39', 'token=-1e400', 'token=-Infinity'):
                continue
            gl_variant('nonfinite', s, what, lambda doc, bufs, what=what: nf_json(doc, what),
                       verbs=gl_pose if what.startswith('token=') else gl_post)
        rl = roles(seeds[s][0])
        for role in ['position', 'anim_input', 'anim_output', 'ibm', 'weights', 'morph']:
            if role not in rl:
                continue
            if s == 'RiggedFigure.glb' and role not in ('position', 'ibm'):
                continue
            for vl, vals in [('nan', [float('nan')]), ('inf', [float('inf')]), ('3e38', [3e38])]:
                if (vl == 'inf') != (role in ('anim_input', 'weights')) and vl != 'nan':
                    continue
                gl_variant('nonfinite', s, 'bin.%s=%s' % (role, vl), lambda doc, bufs, role=role, vals=vals: nf_bin(doc, bufs, role, vals),
                           verbs=gl_post if vl == '3e38' else gl_verbs_fast)
        if 'anim_input' in rl:
            def f(doc, bufs, ai=rl['anim_input']):
                a = doc['accessors'][ai]
                set_components(doc, bufs, ai, [float(a['count'] - i) for i in range(a['count'])])
            gl_variant('nonfinite', s, 'bin.anim_input=decreasing', f, verbs=gl_post)

            def f(doc, bufs, ai=rl['anim_input']):
                set_components(doc, bufs, ai, [1e38 * (i + 1) for i in range(doc['accessors'][ai]['count'])])
            gl_variant('nonfinite', s, 'bin.anim_input=1e38*k', f, verbs=gl_post)
    gl_variant('nonfinite', 'SimpleMorph.gltf', 'weights=1e39', lambda doc, bufs: nf_json(doc, 'weights=1e39'), verbs=gl_post)
    gl_variant('nonfinite', 'SimpleMorph.gltf', 'bin.morph=nan', lambda doc, bufs: nf_bin(doc, bufs, 'morph', [float('nan')]), verbs=gl_post)
    gl_variant('nonfinite', 'SimpleMorph.gltf', 'bin.anim_output=3e38', lambda doc, bufs: nf_bin(doc, bufs, 'anim_output', [3e38]),
               verbs=gl_post)

    # non-UTF-8 names
    BADSTR = [('latin1', b'"Gel\xe9nk"'), ('lone-surrogate-escape', b'"\\ud800x"'), ('overlong', b'"\xc0\xaf"'),
              ('ff-fe', b'"\xff\xfe"'), ('nul-escape', b'"a\\u0000b"'), ('truncated-utf8', b'"ab\xe2\x82"')]
    for s in ['AnimatedTriangle.gltf', 'SimpleSkin.gltf', 'RiggedFigure.glb']:
        for where in ['node', 'mesh', 'animation', 'skin', 'asset.generator']:
            for bl, bs in BADSTR:
                if (where != 'node' or s != 'AnimatedTriangle.gltf') and bl not in ('latin1', 'lone-surrogate-escape'):
                    continue
                if s != 'AnimatedTriangle.gltf' and (bl != 'latin1' or where in ('mesh', 'asset.generator')):
                    continue

                def f(doc, bufs, where=where, bs=bs):
                    ph = '@@NAME@@'
                    if where == 'node':
                        doc['nodes'][0]['name'] = ph
                    elif where == 'mesh':
                        doc['meshes'][0]['name'] = ph
                    elif where == 'animation':
                        if not doc.get('animations'):
                            return None
                        doc['animations'][0]['name'] = ph
                    elif where == 'skin':
                        if not doc.get('skins'):
                            return None
                        doc['skins'][0]['name'] = ph
                    else:
                        doc['asset']['generator'] = ph
                    return {ph: bs}
                if where == 'animation' and not seeds[s][0].get('animations'):
                    continue
                if where == 'skin' and not seeds[s][0].get('skins'):
                    continue
                gl_variant('utf8', s, '%s.name=%s' % (where, bl), f,
                           verbs=[gl_verbs_all[k] for k in ((0, 1, 3, 4) if where == 'animation' else (0, 1, 3))])

    # path escapes (buffers and images), symlinks, special files
    tri_doc, tri_bufs = tri_model()
    tri_bin = bytes(tri_bufs[0])
    passwd_size = os.path.getsize('/etc/passwd') if os.path.exists('/etc/passwd') else 1000
    ESC = [('dotdot', '../../../../../../../../etc/passwd', passwd_size),
           ('pct-dotdot', '%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/%2e%2e/etc/passwd', passwd_size),
           ('absolute', '/etc/passwd', passwd_size), ('file-uri', 'file:///etc/passwd', passwd_size),
           ('http', 'http://127.0.0.1:1/x.bin', len(tri_bin)),
           ('dotdot-legit', '../outside/tri.bin', len(tri_bin)),
           ('pct-dotdot-legit', '%2e%2e/outside/tri.bin', len(tri_bin)),
           ('subdir-dotdot-legit', 'sub/../../outside/tri.bin', len(tri_bin)),
           ('backslash-dotdot-legit', '..\\outside\\tri.bin', len(tri_bin)),
           ('dev-zero', '/dev/zero', len(tri_bin)), ('proc-self-environ', '/proc/self/environ', len(tri_bin))]

    def esc_files(main_bytes, kind_ext, extra=None):
        files = {'model/in' + kind_ext: main_bytes, 'outside/tri.bin': tri_bin, 'model/sub/.keep': b''}
        files.update(extra or {})
        return files

    def tri_with_uri(uri, length, ext='.gltf', image=False):
        doc = copy.deepcopy(tri_doc)
        if image:
            doc['buffers'] = [{'byteLength': len(tri_bin), 'uri': 'tri.bin'}]
            doc['images'] = [{'uri': uri}]
            doc['textures'] = [{'source': 0}]
            doc['materials'] = [{'pbrMetallicRoughness': {'baseColorTexture': {'index': 0}}}]
            doc['meshes'][0]['primitives'][0]['material'] = 0
        else:
            doc['buffers'] = [{'byteLength': length, 'uri': uri}]
        text = json.dumps(doc, separators=(',', ':')).encode()
        return text if ext == '.gltf' else glb_pack(text)

    esc_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('pose', ['pose', '{in}', '--time', '0.5', '--json'], json_out=True),
                 verb('convert.glb', ['convert', '{in}', '{d}/OUT.glb'], ['OUT.glb'])]
    for label, uri, length in ESC:
        for ext in ['.gltf', '.glb']:
            if ext == '.glb' and label not in ('dotdot', 'absolute', 'dotdot-legit', 'dev-zero'):
                continue
            extra = {'model/tri.bin': tri_bin}
            add(Variant('escape', 'Tri' + ext, 'buffer.uri=' + label,
                        lambda uri=uri, length=length, ext=ext, extra=extra: esc_files(tri_with_uri(uri, length, ext), ext, extra),
                        'model/in' + ext, kind='escape' if label not in ('http', 'dev-zero') else 'normal'),
                esc_verbs if label != 'dotdot' else esc_verbs + gl_verbs_all[3:])
        if label in ('dotdot', 'absolute', 'dotdot-legit', 'file-uri'):
            add(Variant('escape', 'Tri.gltf', 'image.uri=' + label,
                        lambda uri=uri: esc_files(tri_with_uri(uri, 0, '.gltf', image=True), '.gltf', {'model/tri.bin': tri_bin}),
                        'model/in.gltf', kind='escape'), esc_verbs[:1] + [gl_verbs_all[4]])
    for label, target, length in [('symlink-abs', '/etc/passwd', passwd_size), ('symlink-rel', '../outside/tri.bin', len(tri_bin)),
                                  ('symlink-dir', '../outside', len(tri_bin))]:
        for ext in ['.gltf', '.glb']:
            uri = 'link.bin' if label != 'symlink-dir' else 'linkdir/tri.bin'
            add(Variant('escape', 'Tri' + ext, 'buffer.' + label,
                        lambda uri=uri, length=length, ext=ext, target=target, label=label: esc_files(
                            tri_with_uri(uri, length, ext), ext, {('model/link.bin' if label != 'symlink-dir' else 'model/linkdir'): Symlink(target)}),
                        'model/in' + ext, kind='escape'), esc_verbs)
    # with --allow-external-uris a legitimate ../ buffer must load
    ext_verbs = [verb('info+allow', ['info', '{in}', '--json', '--allow-external-uris'], json_out=True, kind='external'),
                 verb('pose+allow', ['pose', '{in}', '--time', '0.5', '--json', '--allow-external-uris'], json_out=True, kind='external')]
    for ext in ['.gltf', '.glb']:
        add(Variant('external', 'Tri' + ext, 'buffer.uri=../outside/tri.bin',
                    lambda ext=ext: esc_files(tri_with_uri('../outside/tri.bin', len(tri_bin), ext), ext), 'model/in' + ext), ext_verbs)
    # special files as buffers or as the input itself
    for label, files, main in [
        ('buffer=fifo', lambda: {'in.gltf': tri_with_uri('pipe.bin', len(tri_bin)), 'pipe.bin': Fifo()}, 'in.gltf'),
        ('glb-buffer=fifo', lambda: {'in.glb': tri_with_uri('pipe.bin', len(tri_bin), '.glb'), 'pipe.bin': Fifo()}, 'in.glb'),
        ('buffer=directory', lambda: {'in.gltf': tri_with_uri('sub', len(tri_bin)), 'sub/.keep': b''}, 'in.gltf'),
        ('glb-buffer=directory', lambda: {'in.glb': tri_with_uri('sub', len(tri_bin), '.glb'), 'sub/.keep': b''}, 'in.glb'),
        ('buffer=empty-uri', lambda: {'in.gltf': tri_with_uri('', len(tri_bin))}, 'in.gltf'),
        ('input=fifo', lambda: {'in.gltf': Fifo()}, 'in.gltf'),
        ('input=directory', lambda: {'in.gltf/.keep': b''}, 'in.gltf'),
        ('input=dev-zero-symlink', lambda: {'in.glb': Symlink('/dev/zero')}, 'in.glb'),
        ('input=empty', lambda: {'in.gltf': b''}, 'in.gltf'),
    ]:
        add(Variant('special', 'Tri', label, files, main), gl_verbs_all[:1])

    # huge but cheap structures
    for label, n, flat in [('chain100000', 100000, False), ('roots100000', 100000, True)]:
        add(Variant('hugechain', 'constructed.gltf', label, lambda n=n, flat=flat: {'in.gltf': chain_gltf(n, flat)}, 'in.gltf'),
            gl_verbs_all)

    # semantic references out of range
    def badref(doc, bufs, what):
        rl = roles(doc)
        p0 = doc['meshes'][0]['primitives'][0]
        if what == 'joints=200':
            a = doc['accessors'][rl['joints']]
            set_components(doc, bufs, rl['joints'], [200 if CSIZE[a['componentType']] == 1 else 60000], which=[0, 5])
        elif what == 'indices=0xFFFF':
            a = doc['accessors'][rl['indices']]
            set_components(doc, bufs, rl['indices'], [(1 << (8 * CSIZE[a['componentType']])) - 1], which=[1])
        elif what == 'skin.joints=[]':
            doc['skins'][0]['joints'] = []
        elif what == 'ibm.count=1':
            doc['accessors'][rl['ibm']]['count'] = 1
        elif what == 'primitives=[]':
            doc['meshes'][0]['primitives'] = []
        elif what == 'no-POSITION':
            p0['attributes'].pop('POSITION')
        elif what == 'channel.node=99999':
            doc['animations'][0]['channels'][0]['target']['node'] = 99999
        elif what == 'channel.sampler=-5':
            doc['animations'][0]['channels'][0]['sampler'] = -5
        elif what == 'sampler.input=output':
            s = doc['animations'][0]['samplers'][0]
            s['input'] = s['output']
        elif what == 'cubicspline-short':
            doc['animations'][0]['samplers'][0]['interpolation'] = 'CUBICSPLINE'
        elif what == 'node.mesh=99999':
            doc['nodes'][0]['mesh'] = 99999
        elif what == 'node.skin=99999':
            doc['nodes'][0]['skin'] = 99999
        elif what == 'componentType=5130':
            doc['accessors'][rl['position']]['componentType'] = 5130
        elif what == 'type=MAT5':
            doc['accessors'][rl['position']]['type'] = 'MAT5'
        elif what == 'path=weights-no-targets':
            doc['animations'][0]['channels'][0]['target']['path'] = 'weights'
        elif what == 'mode=99':
            p0['mode'] = 99
        elif what == 'bufferView=-1':
            doc['accessors'][rl['position']]['bufferView'] = -1
        elif what == 'buffer=7':
            doc['bufferViews'][doc['accessors'][rl['position']]['bufferView']]['buffer'] = 7
        elif what == 'scene=5':
            doc['scene'] = 5

    for s, whats in [('SimpleSkin.gltf', ['joints=200', 'indices=0xFFFF', 'skin.joints=[]', 'ibm.count=1', 'primitives=[]',
                                          'no-POSITION', 'channel.node=99999', 'channel.sampler=-5', 'sampler.input=output',
                                          'cubicspline-short', 'node.mesh=99999', 'node.skin=99999', 'componentType=5130',
                                          'type=MAT5', 'path=weights-no-targets', 'mode=99', 'bufferView=-1', 'buffer=7', 'scene=5']),
                     ('RiggedFigure.glb', ['joints=200', 'indices=0xFFFF', 'ibm.count=1', 'cubicspline-short'])]:
        for what in whats:
            gl_variant('badref', s, what, lambda doc, bufs, what=what: badref(doc, bufs, what), verbs=gl_cyc[1:])

    # materials, textures and images: decoded only to render (the others carry the bytes over)
    def material_damage(doc, bufs, what):
        im = doc['images'][0]
        view = doc['bufferViews'][im['bufferView']]
        off, n = view.get('byteOffset', 0), view['byteLength']
        buf = bufs[view.get('buffer', 0)]
        if what == 'image-garbage':
            buf[off:off + n] = bytes((i * 73 + 11) % 256 for i in range(n))
        elif what == 'image-truncated':
            buf[off + 64:off + n] = bytes(n - 64)
        elif what == 'image-huge-png':
            # a PNG header claiming 100000 x 100000 pixels: refused before anything is decoded
            hdr = b'\x89PNG\r\n\x1a\n' + struct.pack('>I', 13) + b'IHDR' + struct.pack('>IIBBBBB', 100000, 100000, 8, 6, 0, 0, 0)
            hdr += struct.pack('>I', zlib.crc32(hdr[12:]) & 0xffffffff)
            buf[off:off + len(hdr)] = hdr
            im['mimeType'] = 'image/png'
        elif what == 'alphaMode=WRONG':
            doc['materials'][0]['alphaMode'] = 'WRONG'
        elif what == 'texture.source=9':
            doc['textures'][0]['source'] = 9
        elif what == 'baseColorTexture=9':
            doc['materials'][0].setdefault('pbrMetallicRoughness', {})['baseColorTexture'] = {'index': 9}
        elif what == 'bvh_channels=bad':
            doc['nodes'][0].setdefault('extras', {})['animkit_bvh_channels'] = 'Xposition Wrotation'
        elif what == 'TEXCOORD_0-short':
            doc['accessors'][doc['meshes'][0]['primitives'][0]['attributes']['TEXCOORD_0']]['count'] = 3

    for what in ['image-garbage', 'image-truncated', 'image-huge-png', 'alphaMode=WRONG', 'texture.source=9',
                 'baseColorTexture=9', 'bvh_channels=bad', 'TEXCOORD_0-short']:
        gl_variant('material', 'CesiumMan.glb', what, lambda doc, bufs, what=what: material_damage(doc, bufs, what),
                   verbs=gl_post)

    # ---------------- BVH ----------------
    bvh_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('pose', ['pose', '{in}', '--frame', '0', '--json'], json_out=True),
                 verb('convert.glb', ['convert', '{in}', '{d}/OUT.glb'], ['OUT.glb'])]
    bvh_seeds = {
        'sinusoidal.bvh': rd(os.path.join(B, 'fairmotion/sinusoidal.bvh')),
        'blender_arm.bvh': rd(os.path.join(G, 'blender/blender_arm.bvh')),
        'run24.bvh': rd(os.path.join(B, 'bandai-namco/dataset-1_run_normal_001.bvh')),
        'cmu01_01_f20.bvh': bvh_truncate_frames(rd(os.path.join(B, 'cmu/01_01.bvh')), 20),
    }

    def bvh_variant(cls, seed, label, make_bytes, verbs=None, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.bvh': make_bytes()}, 'in.bvh', kind), verbs or bvh_verbs)

    for s, b in bvh_seeds.items():
        bvh_variant('seed', s, '', lambda b=b: b, bvh_verbs + [verb('convert.bvh', ['convert', '{in}', '{d}/OUT.bvh'], ['OUT.bvh'])],
                    kind='seed')
    for s, b in bvh_seeds.items():
        mi = b.index(b'MOTION')
        fl = b.index(b'Frames:')
        ft = b.index(b'Frame Time:')
        first = b.index(b'\n', ft) + 1
        extra = [mi, mi + 3, fl + 8, ft + 5, first + 10, b.index(b'\n', first) + 1, len(b) - 5, b.index(b'{') + 1]
        if s in ('sinusoidal.bvh', 'cmu01_01_f20.bvh'):
            for label, cut in truncations(b, extra):
                bvh_variant('truncate', s, label, lambda cut=cut: cut, bvh_verbs[1:2])
        for k in range(3):
            r = rng_for('bvhflip', s, k)
            n = [1, 3, 12][k]
            bvh_variant('byteflip', s, 'k%d.n%d' % (k, n), lambda b=b, r=r, n=n: flip_bytes(b, r, n), bvh_verbs[:2])
        for k in range(3):
            r = rng_for('bvhtok', s, k)
            lo = 0 if k == 0 else first
            out, used = token_flips(b, r, [2, 1, 4][k], lo)
            bvh_variant('tokenflip', s, '%s.%s' % ('hier' if k == 0 else 'motion', ','.join(used)), lambda out=out: out, bvh_verbs[1:])

    sx = bvh_seeds['sinusoidal.bvh']

    def bvh_sub(b, old, new):
        assert old in b, old
        return b.replace(old, new, 1)

    for label, val in [('1e8', b'100000000'), ('2^31', b'2147483648'), ('2^32+1', b'4294967297'), ('1e30', b'1e30'), ('-1', b'-1'),
                       ('20digits', b'99999999999999999999'), ('2^31-1', b'2147483647'), ('0', b'0'), ('nan', b'nan'), ('1', b'1')]:
        bvh_variant('hugecount', 'sinusoidal.bvh', 'Frames=' + label, lambda val=val: bvh_sub(sx, b'Frames: 120', b'Frames: ' + val),
                    bvh_verbs[1:2])
    for label, val in [('0', b'0'), ('-1', b'-1'), ('1e-320', b'1e-320'), ('1e300', b'1e300'), ('nan', b'nan'), ('1e39', b'1e39'),
                       ('1e-45', b'1e-45')]:
        bvh_variant('hugecount', 'sinusoidal.bvh', 'FrameTime=' + label,
                    lambda val=val: bvh_sub(sx, b'Frame Time: 0.016666666666666666', b'Frame Time: ' + val),
                    bvh_verbs[1:] + [verb('convert.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--fps', '30'], ['OUT.bvh'])])
    for label, val in [('2^31-1', b'2147483647'), ('1e9', b'1000000000'), ('7', b'7'), ('0', b'0')]:
        bvh_variant('hugecount', 'sinusoidal.bvh', 'CHANNELS=' + label,
                    lambda val=val: bvh_sub(sx, b'CHANNELS 3 Xrotation Yrotation Zrotation\n\t\tJOINT child2',
                                            b'CHANNELS ' + val + b' Xrotation Yrotation Zrotation\n\t\tJOINT child2'), bvh_verbs[1:2])
    # deep nesting and many joints
    bvh_variant('deepnest', 'constructed.bvh', 'joints20000', lambda: bvh_chain(20000))
    bvh_variant('hugechain', 'constructed.bvh', 'joints100000', lambda: bvh_chain(100000))
    bvh_variant('hugechain', 'constructed.bvh', 'roots100000', lambda: bvh_roots(100000))
    bvh_variant('hugechain', 'constructed.bvh', 'frames200000', lambda: bvh_chain(2, 200000))
    # non-finite and overflowing numbers
    lines = sx.split(b'\n')
    fi = lines.index(b'Frame Time: 0.016666666666666666') + 1

    def motion_with(vals_at):
        ls = list(lines)
        cells = ls[fi].split()
        for k, v in vals_at:
            cells[k] = v
        ls[fi] = b'\t' + b' '.join(cells)
        return b'\n'.join(ls)

    for label, v in [('1e300', b'1e300'), ('-1e300', b'-1e300'), ('1e39', b'1e39'), ('1e309', b'1e309'), ('nan', b'nan'),
                     ('inf', b'inf'), ('-inf', b'-inf'), ('NaN', b'NaN'), ('1e-400', b'1e-400'), ('0x10', b'0x10')]:
        bvh_variant('nonfinite', 'sinusoidal.bvh', 'motion.position=' + label, lambda v=v: motion_with([(0, v)]),
                    bvh_verbs + [verb('render', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '64x48'], ['OUT.png'])]
                    if label in ('1e300', '1e39') else bvh_verbs[1:2])
        if label in ('1e300', '1e39', 'nan'):
            bvh_variant('nonfinite', 'sinusoidal.bvh', 'motion.rotation=' + label, lambda v=v: motion_with([(3, v), (7, v)]))
            bvh_variant('nonfinite', 'sinusoidal.bvh', 'offset=' + label,
                        lambda v=v: bvh_sub(sx, b'OFFSET 0.0 5.0 0.0', b'OFFSET 0.0 ' + v + b' 0.0'))
    # non-UTF-8 joint names
    for label, nm in [('latin1', b'Gel\xe9nk'), ('ff-fe', b'\xff\xfe'), ('overlong', b'\xc0\xaf'), ('nul', b'a\x00b'),
                      ('truncated-utf8', b'ab\xe2\x82'), ('1MB', b'x' * 1000000)]:
        bvh_variant('utf8', 'sinusoidal.bvh', 'joint.name=' + label, lambda nm=nm: bvh_sub(sx, b'JOINT child2', b'JOINT ' + nm))
        if label == 'latin1':
            bvh_variant('utf8', 'sinusoidal.bvh', 'root.name=' + label, lambda nm=nm: bvh_sub(sx, b'ROOT base', b'ROOT ' + nm))
    # structural oddities
    for label, fn in [('crlf', lambda: sx.replace(b'\n', b'\r\n')), ('cr-only', lambda: sx.replace(b'\n', b'\r')),
                      ('bom', lambda: b'\xef\xbb\xbf' + sx), ('nul-bytes', lambda: sx.replace(b'\t', b'\0')),
                      ('end-site-children', lambda: bvh_sub(sx, b'\t\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n\t\t\t}',
                                                            b'\t\t\t\tCHANNELS 3 Xrotation Yrotation Zrotation\n\t\t\t\tEnd Site\n{\nOFFSET 0 1 0\nJOINT x\n{\n}\n}\n\t\t\t}')),
                      ('duplicate-name', lambda: bvh_sub(sx, b'JOINT child2', b'JOINT child1')),
                      ('extra-close', lambda: bvh_sub(sx, b'MOTION', b'}\nMOTION')),
                      ('no-motion', lambda: sx[:sx.index(b'MOTION')]),
                      ('motion-twice', lambda: sx + sx[sx.index(b'MOTION'):]),
                      ('frames-without-lines', lambda: bvh_sub(sx[:sx.index(b'Frame Time')] + b'Frame Time: 0.0166\n', b'Frames: 120', b'Frames: 5'))]:
        bvh_variant('structure', 'sinusoidal.bvh', label, fn, kind='seed' if label in ('crlf',) else 'normal',
                    verbs=bvh_verbs if label in ('crlf', 'cr-only', 'motion-twice') else bvh_verbs[1:])

    # ---------------- ASF / AMC (Acclaim) ----------------
    # An .amc finds its skeleton beside it by CMU's naming: in_01.amc reads in.asf.
    asf01 = rd(os.path.join(M, 'cmu_01_01/01.asf'))
    asf11 = rd(os.path.join(M, 'cmu_11_01/11.asf'))
    amc01 = amc_truncate_frames(rd(os.path.join(M, 'cmu_01_01/01_01.amc')), 20)
    asf_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('pose', ['pose', '{in}', '--rest', '--json'], json_out=True),
                 verb('convert.glb', ['convert', '{in}', '{d}/OUT.glb'], ['OUT.glb'])]
    amc_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('pose', ['pose', '{in}', '--frame', '3', '--json'], json_out=True),
                 verb('convert.bvh', ['convert', '{in}', '{d}/OUT.bvh'], ['OUT.bvh'])]

    def with_expect(verbs, expect, names=()):
        return [dict(v, expect_err=list(expect), names=list(names)) for v in verbs]

    def asf_variant(cls, seed, label, make_bytes, verbs=None, kind='normal', expect=()):
        add(Variant(cls, seed, label, lambda: {'in.asf': make_bytes()}, 'in.asf', kind), with_expect(verbs or asf_verbs, expect))

    def amc_variant(cls, seed, label, make_amc, make_asf=lambda: asf01, verbs=None, kind='normal', expect=(), names=()):
        def make():
            f = {'in_01.amc': make_amc()}
            a = make_asf()
            if a is not None:
                f['in.asf'] = a
            return f
        add(Variant(cls, seed, label, make, 'in_01.amc', kind), with_expect(verbs or amc_verbs, expect, names))

    def sub(b, old, new, count=1):
        assert old in b, old
        return b.replace(old, new, count)

    asf_variant('seed', '01.asf', '', lambda: asf01, asf_verbs + [verb('convert.bvh', ['convert', '{in}', '{d}/OUT.bvh'], ['OUT.bvh'])],
                kind='seed')
    asf_variant('seed', '11.asf', '', lambda: asf11, kind='seed')
    amc_variant('seed', '01_01_f20.amc', '', lambda: amc01,
                verbs=amc_verbs + [verb('convert.glb', ['convert', '{in}', '{d}/OUT.glb'], ['OUT.glb'])], kind='seed')
    for label, fn in [('lf', lambda: amc01.replace(b'\r\n', b'\n')), ('cr-only', lambda: amc01.replace(b'\r\n', b'\r')),
                      ('bom', lambda: b'\xef\xbb\xbf' + amc01), ('radians', lambda: sub(amc01, b':DEGREES', b':RADIANS')),
                      ('tabs', lambda: amc01.replace(b' ', b'\t')),
                      ('held-values', lambda: re.sub(rb'\nl(foot|toes) [^\n]*', b'', sub(amc01, b':FULLY-SPECIFIED\r\n', b''))),
                      ('unknown-keyword', lambda: sub(amc01, b':DEGREES', b':DEGREES\r\n:SAMPLES-PER-SECOND 120'))]:
        amc_variant('structure', '01_01_f20.amc', label, fn, kind='seed')
    for label, fn in [('lf', lambda: asf01.replace(b'\r\n', b'\n')), ('cr-only', lambda: asf01.replace(b'\r\n', b'\r')),
                      ('bom', lambda: b'\xef\xbb\xbf' + asf01), ('commas', lambda: asf01.replace(b'direction ', b'direction ,')),
                      ('unknown-section', lambda: asf01 + b':skin body.obj\n  (1 2 3)\n'),
                      ('angle-rad', lambda: sub(asf01, b'angle deg', b'angle rad')),
                      ('root-orientation', lambda: sub(asf01, b'orientation 0 0 0', b'orientation 10 20 30'))]:
        asf_variant('structure', '01.asf', label, fn, kind='seed')
    # truncations, byte flips, hostile number spellings
    for s_, b_, variant in [('01.asf', asf01, asf_variant), ('01_01_f20.amc', amc01, amc_variant)]:
        extra = [b_.index(b':root') if b'.asf' in s_.encode() else b_.index(b':DEGREES'), len(b_) - 3]
        for label, cut in truncations(b_, extra):
            variant('truncate', s_, label, lambda cut=cut: cut, verbs=asf_verbs[1:2] if variant is asf_variant else amc_verbs[1:2])
        for k in range(3):
            r = rng_for('acclaimflip', s_, k)
            n = [1, 3, 12][k]
            variant('byteflip', s_, 'k%d.n%d' % (k, n), lambda b_=b_, r=r, n=n: flip_bytes(b_, r, n),
                    verbs=(asf_verbs if variant is asf_variant else amc_verbs)[:2])
        for k in range(3):
            r = rng_for('acclaimtok', s_, k)
            out, used = token_flips(b_, r, [1, 2, 6][k], b_.index(b':bonedata') if variant is asf_variant else 0)
            variant('tokenflip', s_, 'k%d.%s' % (k, ','.join(used)), lambda out=out: out,
                    verbs=(asf_verbs if variant is asf_variant else amc_verbs)[:2])
    # what the reader must name (each case checks the words of its message)
    for label, fn, expect in [
        ('undefined-bone', lambda: sub(asf01, b'lfemur ltibia', b'lfemur ltibia bogus'), ['line ', 'no bone named "bogus"']),
        ('two-parents', lambda: sub(asf01, b'ltibia lfoot', b'ltibia lfoot lfemur'), ['"lfemur" has two parents']),
        ('cycle', lambda: sub(sub(asf01, b'root lhipjoint rhipjoint', b'root rhipjoint'), b'lfoot ltoes', b'lfoot ltoes\r\n    ltoes lhipjoint'),
         ['form a cycle', 'never reach the root']),
        ('self-parent', lambda: sub(asf01, b'ltibia lfoot', b'ltibia lfoot ltibia'), ['its own parent']),
        ('root-as-child', lambda: sub(asf01, b'ltibia lfoot', b'ltibia lfoot root'), ['the root cannot be a child']),
        ('unattached', lambda: sub(asf01, b'    rhipjoint rfemur\r\n', b''), ['"rfemur" is not attached']),
        ('no-hierarchy', lambda: asf01[:asf01.index(b':hierarchy')], ['is not attached by :hierarchy']),
        ('hierarchy-no-end', lambda: asf01[:asf01.rindex(b'end')], [':hierarchy has no "end"']),
        ('bone-no-end', lambda: sub(asf01, b'    limits (-10.0 170.0)\r\n  end', b'    limits (-10.0 170.0)\r\n'), ['has no "end"']),
        ('unknown-bone-keyword', lambda: sub(asf01, b'length 7.1578', b'lenght 7.1578'), ['unknown keyword "lenght" in bone "lfemur"']),
        ('unknown-root-keyword', lambda: sub(asf01, b'axis XYZ', b'scale 2'), ['unknown keyword "scale" in :root']),
        ('unknown-unit', lambda: sub(asf01, b'mass 1.0', b'time 1.0'), ['unknown unit "time"']),
        ('angle=grad', lambda: sub(asf01, b'angle deg', b'angle grad'), ['angle takes deg or rad']),
        ('length-unit=0', lambda: sub(asf01, b'length 0.45', b'length 0'), ['length unit must be positive']),
        ('limits-short', lambda: sub(asf01, b'           (-70.0 70.0)\r\n', b'', 1), ['(min max) pairs', 'only 2 before']),
        ('limits-long', lambda: sub(asf01, b'(-60.0 70.0)', b'(-60.0 70.0) (1 2)'), ['more than 3 (min max) pairs']),
        ('limits-before-dof', lambda: sub(asf01, b'    dof rx ry rz\r\n    limits (-160.0 20.0)', b'    limits (-160.0 20.0)'),
         ['limits before dof']),
        ('dof-twice', lambda: sub(asf01, b'dof rx ry rz', b'dof rx ry rx'), ['dof rx listed twice']),
        ('dof-unknown', lambda: sub(asf01, b'dof rx ry rz', b'dof rx ry rw'), ['unknown dof "rw"']),
        ('duplicate-bone', lambda: sub(asf01, b'name rfemur', b'name lfemur'), ['a second bone named "lfemur"']),
        ('bone-named-root', lambda: sub(asf01, b'name lfemur', b'name root'), ['cannot be named "root"']),
        ('no-direction', lambda: re.sub(rb'(name lfemur\r\n)\s*direction[^\n]*\n', rb'\1', asf01, count=1), ['has no direction']),
        ('negative-length', lambda: sub(asf01, b'length 7.1578', b'length -7.1578'), ['is negative']),
        ('section-twice', lambda: asf01 + b':units\n  mass 1\n', ['a second :units']),
        ('garbage', lambda: b'garbage\n' + asf01, ['not an ASF file']),
        ('empty', lambda: b'', ['not an ASF file']),
        ('comments-only', lambda: b'# nothing\n' * 10, ['not an ASF file']),
        ('nul-bytes', lambda: asf01.replace(b' ', b'\0'), ['line ']),
    ]:
        asf_variant('structure', '01.asf', label, fn, verbs=asf_verbs[:2], expect=expect)
    for label, fn, expect in [
        ('dof-count', lambda: sub(amc01, b'lfemur 4.00236 1.20472 -13.8412', b'lfemur 4.00236 1.20472'),
         ['line 31', '"lfemur" has 3 degree(s) of freedom', 'has 2 value(s)']),
        ('root-count', lambda: sub(amc01, b'root 9.37216 17.8693 -17.3198 -2.01677 -7.59696 -3.23164', b'root 9.37216'),
         ['"root" has 6 degree(s)', 'order tx ty tz rx ry rz']),
        ('unknown-bone', lambda: sub(amc01, b'lfemur 4.00236', b'lfemurx 4.00236'), ['no bone named "lfemurx"', 'in.asf']),
        ('bone-twice', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes -4.61789\r\nltoes -4.61789'), ['appears twice in frame 1']),
        ('frame-jump', lambda: sub(amc01, b'\n2\r\n', b'\n4\r\n'), ['frame 4 follows frame 1']),
        ('frame-twice', lambda: sub(amc01, b'\n2\r\n', b'\n1\r\n'), ['frame 1 follows frame 1']),
        ('frame-huge', lambda: sub(amc01, b'\n2\r\n', b'\n99999999999999\r\n'), ['too large']),
        ('keyword-after-frames', lambda: sub(amc01, b'\n2\r\n', b'\n:RADIANS\r\n2\r\n'), ['after the first frame']),
        ('line-before-frame', lambda: sub(amc01, b':DEGREES\r\n', b':DEGREES\r\nroot 0 0 0 0 0 0\r\n'), ['before the first frame number']),
        ('no-frames', lambda: amc01[:amc01.index(b'\n1\r\n') + 1], ['holds no frames']),
        ('missing-bone', lambda: sub(amc01, b'ltoes -4.61789\r\n', b''), ['frame 1 has no line for bone "ltoes"', 'FULLY-SPECIFIED']),
        ('value=nan', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes nan'), ['"nan" is not a finite number']),
        ('value=inf', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes -inf'), ['"-inf"']),
        ('value=1e39', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes 1e39'), ['"1e39"', 'single precision']),
        ('value=1e309', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes 1e309'), ['"1e309"']),
        ('value=0x10', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes 0x10'), ['"0x10"']),
        ('value=1,5', lambda: sub(amc01, b'ltoes -4.61789', b'ltoes 1,5'), ['"1,5"']),
        ('root-translation-overflow', lambda: sub(amc01, b'root 9.37216 17.8693', b'root 3.4e38 17.8693'), ['"root"', 'single precision']),
    ]:
        # (info reads the files without making the scene, where a sum overflows)
        amc_variant('structure', '01_01_f20.amc', label, fn,
                    make_asf=(lambda: sub(asf01, b'position 0 0 0', b'position 3e38 0 0')) if 'overflow' in label else (lambda: asf01),
                    verbs=amc_verbs[1:] if 'overflow' in label else amc_verbs[:2], expect=expect)
    # the skeleton: not beside the AMC, or itself hostile (then the message names the ASF)
    amc_variant('structure', '01_01_f20.amc', 'no-asf', lambda: amc01, make_asf=lambda: None, verbs=amc_verbs[:2],
                expect=['in.asf', 'in_01.asf', '--asf'])
    amc_variant('structure', '01_01_f20.amc', 'asf-cycle', lambda: amc01,
                make_asf=lambda: sub(sub(asf01, b'root lhipjoint rhipjoint', b'root rhipjoint'), b'lfoot ltoes', b'lfoot ltoes\r\n    ltoes lhipjoint'),
                verbs=amc_verbs[:2], expect=['form a cycle'], names=['in.asf'])
    amc_variant('structure', '01_01_f20.amc', 'asf-of-another-subject', lambda: amc01, make_asf=lambda: asf11, kind='seed')
    amc_variant('structure', '01_01_f20.amc', 'asf-empty', lambda: amc01, make_asf=lambda: b'', verbs=amc_verbs[:2],
                expect=['not an ASF file'], names=['in.asf'])
    add(Variant('structure', '01_01_f20.amc', 'asf-option', lambda: {'in_01.amc': amc01, 'skel/x.asf': asf01}, 'in_01.amc', 'seed'),
        [verb('pose', ['pose', '{in}', '--frame', '3', '--json', '--asf', '{d}/skel/x.asf'], json_out=True)])
    add(Variant('structure', '01_01_f20.amc', 'asf-option-missing', lambda: {'in_01.amc': amc01, 'in.asf': asf01}, 'in_01.amc'),
        [verb('info', ['info', '{in}', '--asf', '{d}/nope.asf'], names=['nope.asf'], expect_err=['nope.asf'])])
    # non-finite numbers in the skeleton
    for label, old, new, token in [
            ('length=nan', b'length 7.1578', b'length nan', 'nan'), ('length=inf', b'length 7.1578', b'length inf', 'inf'),
            ('length=1e39', b'length 7.1578', b'length 1e39', '1e39'), ('length=1e400', b'length 7.1578', b'length 1e400', '1e400'),
            ('direction=1e39', b'direction 0.34202 -0.939693 0', b'direction 0.34202 1e39 0', '1e39'),
            ('axis=nan', b'axis 0 0 20', b'axis 0 nan 20', 'nan'), ('axis=1e300', b'axis 0 0 20', b'axis 0 1e300 20', '1e300'),
            ('limit=nan', b'(-160.0 20.0)', b'(-160.0 nan)', 'nan'),
            ('position=1e39', b'position 0 0 0', b'position 1e39 0 0', '1e39'),
            ('orientation=inf', b'orientation 0 0 0', b'orientation inf 0 0', 'inf')]:
        asf_variant('nonfinite', '01.asf', label, lambda old=old, new=new: sub(asf01, old, new), verbs=asf_verbs[:2],
                    expect=['line ', '"%s"' % token])
    # a tiny length unit is only a unit (1e300 m each): the skeleton loads
    asf_variant('nonfinite', '01.asf', 'length-unit=1e-300', lambda: sub(asf01, b'length 0.45', b'length 1e-300'))
    for label, old, new in [('limit=inf', b'(-160.0 20.0)', b'(-inf inf)'),
                            ('direction=0', b'direction 0.34202 -0.939693 0', b'direction 0 0 0'),
                            ('direction=1e-300', b'direction 0.34202 -0.939693 0', b'direction 1e-300 0 0'),
                            ('direction-unnormalised', b'direction 0.34202 -0.939693 0', b'direction 3.4202 -9.39693 0'),
                            ('limits-reversed', b'(-160.0 20.0)', b'(20.0 -160.0)'), ('length=0', b'length 7.1578', b'length 0')]:
        asf_variant('nonfinite', '01.asf', label, lambda old=old, new=new: sub(asf01, old, new), kind='seed')
        amc_variant('nonfinite', '01_01_f20.amc', 'asf.' + label, lambda: amc01, make_asf=lambda old=old, new=new: sub(asf01, old, new),
                    kind='seed')
    # deep, wide and long
    asf_variant('deepnest', 'constructed.asf', 'bones20000', lambda: asf_chain(20000), verbs=asf_verbs[:2], expect=['deeper than 1024'])
    asf_variant('deepnest', 'constructed.asf', 'bones1023', lambda: asf_chain(1023), verbs=asf_verbs[:2], expect=['deeper than 1024'])
    asf_variant('deepnest', 'constructed.asf', 'bones1022', lambda: asf_chain(1022), kind='seed')
    asf_variant('hugechain', 'constructed.asf', 'roots50000', lambda: asf_chain(50000, flat=True), verbs=asf_verbs[:2])
    amc_variant('hugechain', 'constructed.amc', 'frames100000', lambda: amc_frames(1, 100000), make_asf=lambda: asf_chain(1))
    amc_variant('hugechain', 'constructed.amc', 'bones1000x20', lambda: amc_frames(1000, 20), make_asf=lambda: asf_chain(1000, flat=True))
    amc_variant('hugecount', '01_01_f20.amc', 'held-frames200000',
                lambda: b':DEGREES\n' + b''.join(b'%d\n' % (f + 1) for f in range(200000)), verbs=amc_verbs[:2],
                expect=['more values than one per byte'])
    # names: Latin-1 in both files (matched as the ASF's), bytes that are no text, a megabyte
    for label, nm in [('latin1', b'Gel\xe9nk'), ('ff-fe', b'\xff\xfe'), ('nul', b'a\x00b'), ('1MB', b'x' * 1000000)]:
        amc_variant('utf8', 'constructed.amc', 'bone.name=' + label, lambda nm=nm: amc_frames(3, 2, name=lambda i, nm=nm: nm + b'%d' % i),
                    make_asf=lambda nm=nm: asf_chain(3, name=lambda i, nm=nm: nm + b'%d' % i))
        if label == 'latin1':
            asf_variant('utf8', '01.asf', 'name=' + label, lambda nm=nm: sub(asf01, b':name VICON', b':name ' + nm), kind='seed')

    # ---------------- OSIM ----------------
    arm_osim = rd(os.path.join(OS, 'arm26/arm26.osim'))
    small_osim = osim_small()
    osim_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                  verb('pose', ['pose', '{in}', '--json', '--time', '0'], json_out=True)]
    arm_trc_bytes = rd(os.path.join(OS, 'arm26/arm26_elbow_flex.trc'))
    solve_osim = verb('solve', ['solve', '{d}/arm26.trc', '--skeleton', '{in}', '--ball-joints', '--threads', '1', '--json'], json_out=True)
    solve_osim_coords = verb('solve.coordinates', ['solve', '{d}/arm26.trc', '--skeleton', '{in}', '--coordinates', '--threads', '1',
                                                   '--out', '{d}/OUT.mot', '--json'], ['OUT.mot'], json_out=True)

    def osim_variant(cls, seed, label, make_bytes, verbs=None, kind='normal', with_trc=False):
        def make():
            f = {'in.osim': make_bytes()}
            if with_trc:
                f['arm26.trc'] = arm_trc_bytes
            return f
        add(Variant(cls, seed, label, make, 'in.osim', kind), verbs or osim_verbs)

    osim_variant('seed', 'arm26.osim', '', lambda: arm_osim, osim_verbs + [solve_osim, solve_osim_coords], kind='seed', with_trc=True)
    osim_variant('seed', 'small.osim', '', lambda: small_osim, kind='seed')
    for s, b, solve in [('arm26.osim', arm_osim, True), ('small.osim', small_osim, False)]:
        vs = osim_verbs + ([solve_osim, solve_osim_coords] if solve else [])
        for label, cut in truncations(b, [b.index(b'<JointSet'), b.index(b'<MarkerSet') + 5]):
            osim_variant('truncate', s, label, lambda cut=cut: cut, osim_verbs)
        for k in range(3):
            r = rng_for('osimflip', s, k)
            n = [1, 4, 16][k]
            osim_variant('byteflip', s, 'k%d.n%d' % (k, n), lambda b=b, r=r, n=n: flip_bytes(b, r, n), vs, with_trc=solve)
        for k in range(3):
            r = rng_for('osimtok', s, k)
            out, used = token_flips(b, r, [1, 3, 10][k], b.index(b'<BodySet'))
            osim_variant('tokenflip', s, 'k%d.%s' % (k, ','.join(used)), lambda out=out: out, vs, with_trc=solve)
    # deep XML and deep body chains
    for kind in ['element', 'model-child']:
        def mk(kind=kind):
            deep = b'<a>' * 20000 + b'</a>' * 20000
            if kind == 'element':
                return b'<?xml version="1.0"?>\n<OpenSimDocument Version="40000">' + deep + b'</OpenSimDocument>\n'
            return small_osim.replace(b'<BodySet name="bodyset">', deep + b'<BodySet name="bodyset">')
        osim_variant('deepnest', 'small.osim', 'xml-%s20000' % kind, mk)
    osim_variant('deepnest', 'small.osim', 'xml-unclosed20000',
                 lambda: b'<?xml version="1.0"?>\n<OpenSimDocument Version="40000">' + b'<a>' * 20000)
    osim_variant('deepnest', 'constructed.osim', 'bodies20000-forward', lambda: osim_chain(20000, False))
    osim_variant('deepnest', 'constructed.osim', 'bodies20000-reverse', lambda: osim_chain(20000, True))
    # cycles
    def osim_cyc(what):
        b = small_osim
        if what == 'joint-self-parent':
            return b.replace(b'<socket_parent>/bodyset/pelvis</socket_parent>', b'<socket_parent>/bodyset/upper</socket_parent>', 1)
        if what == 'two-cycle':
            # upper's parent is lower and lower's parent is upper; pelvis alone on the ground
            b = b.replace(b'<socket_parent>/bodyset/pelvis</socket_parent>', b'<socket_parent>/bodyset/lower</socket_parent>', 1)
            return b
        if what == 'child-of-two-joints':
            return b.replace(b'</objects></JointSet>', b'<WeldJoint name="again"><socket_parent_frame>/ground</socket_parent_frame>'
                             b'<socket_child_frame>/bodyset/lower</socket_child_frame></WeldJoint></objects></JointSet>')
        if what == 'ground-as-child':
            return b.replace(b'</objects></JointSet>', b'<WeldJoint name="g"><socket_parent_frame>/bodyset/lower</socket_parent_frame>'
                             b'<socket_child_frame>/ground</socket_child_frame></WeldJoint></objects></JointSet>')
        if what == 'unknown-body':
            return b.replace(b'<socket_parent>/bodyset/pelvis</socket_parent>', b'<socket_parent>/bodyset/nobody</socket_parent>', 1)
        if what == 'marker-unknown-body':
            return b.replace(b'/bodyset/lower</socket_parent_frame><location>', b'/bodyset/nobody</socket_parent_frame><location>')
        if what == 'frame-path-dotdot':
            return b.replace(b'<socket_parent>/bodyset/pelvis</socket_parent>', b'<socket_parent>/bodyset/../ground</socket_parent>', 1)
        if what == 'offset-frame-self':
            return b.replace(b'<socket_parent>/bodyset/pelvis</socket_parent>', b'<socket_parent>hip_p_offset</socket_parent>', 1)
        if what == 'no-bodies':
            return re.sub(rb'<Body name="[^"]*"><mass>1</mass></Body>\n', b'', b)
        if what == 'version=1':
            return b.replace(b'Version="40000"', b'Version="1"')
        if what == 'version=huge':
            return b.replace(b'Version="40000"', b'Version="99999999999999999999"')
    for what in ['joint-self-parent', 'two-cycle', 'child-of-two-joints', 'ground-as-child', 'unknown-body', 'marker-unknown-body',
                 'frame-path-dotdot', 'offset-frame-self', 'no-bodies', 'version=1', 'version=huge']:
        osim_variant('cycle', 'small.osim', what, lambda what=what: osim_cyc(what))
    # non-finite numbers
    for label, old, new in [('translation=1e39', b'<translation>0 0.5 0</translation>', b'<translation>1e39 0.5 0</translation>'),
                            ('translation=1e300', b'<translation>0 0.5 0</translation>', b'<translation>1e300 0.5 0</translation>'),
                            ('translation=1e400', b'<translation>0 0.5 0</translation>', b'<translation>1e400 0.5 0</translation>'),
                            ('translation=nan', b'<translation>0 0.5 0</translation>', b'<translation>nan 0.5 0</translation>'),
                            ('translation=inf', b'<translation>0 0.5 0</translation>', b'<translation>inf 0.5 0</translation>'),
                            ('orientation=1e300', b'<orientation>0 0 0</orientation>', b'<orientation>1e300 0 0</orientation>'),
                            ('orientation=1e39', b'<orientation>0 0 0</orientation>', b'<orientation>1e39 1e39 0</orientation>'),
                            ('location=1e39', b'<location>0 0.1 0</location>', b'<location>1e39 0.1 0</location>'),
                            ('translation=4-numbers', b'<translation>0 0.5 0</translation>', b'<translation>0 0.5 0 0</translation>')]:
        osim_variant('nonfinite', 'small.osim', label, lambda old=old, new=new: small_osim.replace(old, new, 1))
    for label, old, new in [('default_value=1e300', b'<default_value>0</default_value>', b'<default_value>1e300</default_value>'),
                            ('default_value=1e39', b'<default_value>0</default_value>', b'<default_value>1e39</default_value>'),
                            ('default_value=nan', b'<default_value>0</default_value>', b'<default_value>nan</default_value>')]:
        osim_variant('nonfinite', 'arm26.osim', label, lambda old=old, new=new: arm_osim.replace(old, new, 1), osim_verbs + [solve_osim, solve_osim_coords],
                     with_trc=True)
    # non-UTF-8 names and character references
    for label, nm in [('latin1', b'Gel\xe9nk'), ('ff-fe', b'\xff\xfe'), ('ref-surrogate', b'&#xD800;'), ('ref-fffe', b'&#xFFFE;'),
                      ('ref-10ffff', b'&#x10FFFF;'), ('ref-huge', b'&#99999999999;'), ('ref-zero', b'&#0;'), ('ref-x', b'&#x;'),
                      ('amp-unterminated', b'a&b')]:
        osim_variant('utf8', 'small.osim', 'body.name=' + label, lambda nm=nm: osim_small(body_name=nm))
        if label in ('latin1', 'ref-surrogate'):
            osim_variant('utf8', 'small.osim', 'marker.name=' + label, lambda nm=nm: osim_small(marker_name=nm))
    osim_variant('utf8', 'arm26.osim', 'marker.name=latin1', lambda: arm_osim.replace(b'<Marker name="r_acromion">', b'<Marker name="r_acromi\xf3n">'),
                 osim_verbs + [solve_osim, solve_osim_coords], with_trc=True)
    osim_variant('structure', 'small.osim', 'doctype-entities',
                 lambda: small_osim.replace(b'<OpenSimDocument', b'<!DOCTYPE x [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>\n<OpenSimDocument', 1))
    osim_variant('structure', 'small.osim', 'cdata-and-pi', lambda: small_osim.replace(b'<mass>1</mass>', b'<mass><![CDATA[1]]></mass><?pi x?>'))
    osim_variant('structure', 'small.osim', 'attr-no-quotes', lambda: small_osim.replace(b'name="pelvis"', b'name=pelvis', 1))
    osim_variant('structure', 'small.osim', 'unclosed-attr', lambda: small_osim.replace(b'name="pelvis"', b'name="pelvis', 1))
    osim_variant('structure', 'small.osim', 'mismatched-tags', lambda: small_osim.replace(b'</Model>', b'</Modle>'))
    # the model's coordinates (issue 20): each an error naming in.osim, for every verb
    couple = (b'<objects><CoordinateCouplerConstraint name="c1"><independent_coordinate_names>r_shoulder_elev'
              b'</independent_coordinate_names><dependent_coordinate_name>r_elbow_flex</dependent_coordinate_name>'
              b'<coupled_coordinates_function><LinearFunction><coefficients>1 0</coefficients></LinearFunction>'
              b'</coupled_coordinates_function></CoordinateCouplerConstraint>%s</objects>')
    back = (b'<CoordinateCouplerConstraint name="c2"><independent_coordinate_names>r_elbow_flex'
            b'</independent_coordinate_names><dependent_coordinate_name>r_shoulder_elev</dependent_coordinate_name>'
            b'<coupled_coordinates_function><Constant><value>0</value></Constant></coupled_coordinates_function>'
            b'</CoordinateCouplerConstraint>')
    cs = re.search(rb'<ConstraintSet name="constraintset">.*?</ConstraintSet>', arm_osim, re.S).group(0)
    for label, fn, says in [
            ('axis-unknown-coordinate', lambda: arm_osim.replace(b'<coordinates>r_shoulder_elev</coordinates>', b'<coordinates>r_wrist</coordinates>', 1),
             'is not one of the joint'),
            ('function-gcvspline', lambda: arm_osim.replace(b'<LinearFunction name="function">\n\t\t\t\t\t\t\t\t<coefficients> 1 0</coefficients>\n\t\t\t\t\t\t\t</LinearFunction>',
                                                           b'<GCVSpline name="function"><x>0 1</x><y>0 1</y></GCVSpline>', 1),
             'GCVSpline is not supported'),
            ('range-min-above-max', lambda: arm_osim.replace(b'<range>-1.5707963300000001 3.1415926500000002</range>', b'<range>3.1 -1.5</range>', 1),
             'min is above its max'),
            ('range-1e300', lambda: arm_osim.replace(b'<range>-1.5707963300000001 3.1415926500000002</range>', b'<range>-1e300 1e300</range>', 1),
             'beyond'),
            ('coupler-cycle', lambda: arm_osim.replace(cs, b'<ConstraintSet name="constraintset">' + (couple % back) + b'</ConstraintSet>', 1),
             'form a cycle'),
            ('coupler-unknown', lambda: arm_osim.replace(cs, b'<ConstraintSet name="constraintset">' + (couple % b'').replace(b'>r_elbow_flex<', b'>nothing<') + b'</ConstraintSet>', 1),
             'which the model lacks'),
            ('joint-ellipsoid', lambda: arm_osim.replace(b'<CustomJoint name="r_elbow"', b'<EllipsoidJoint name="r_elbow"', 1).replace(b'</CustomJoint>\n\t\t\t</objects>', b'</EllipsoidJoint>\n\t\t\t</objects>', 1),
             'EllipsoidJoint is not supported')]:
        osim_variant('coordinates', 'arm26.osim', label, lambda fn=fn: fn(),
                     [dict(v, expect_err=['in.osim', says]) for v in osim_verbs + [solve_osim, solve_osim_coords]], with_trc=True)
    osim_variant('structure', 'small.osim', 'functions-nested',
                 lambda: arm_osim.replace(b'<Constant name="function">', b'<MultiplierFunction><scale>1</scale><function>' * 20 + b'<Constant name="function">', 1))

    # ---------------- OpenSim motion (.mot) on arm26 ----------------
    arm_mot = rd(os.path.join(OS, 'arm26/arm26_InverseKinematics.mot'))
    mot_verbs = [verb('pose', ['pose', '{d}/arm26.osim', '--motion', '{in}', '--time', '0.5', '--json'], json_out=True),
                 verb('convert.bvh', ['convert', '{d}/arm26.osim', '{d}/OUT.bvh', '--motion', '{in}'], ['OUT.bvh'])]

    def mot_variant(cls, seed, label, make_bytes, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.mot': make_bytes(), 'arm26.osim': arm_osim}, 'in.mot', kind), mot_verbs)

    mot_variant('seed', 'arm26_InverseKinematics.mot', '', lambda: arm_mot, kind='seed')
    mnl = [m.start() for m in re.finditer(b'\n', arm_mot)]
    for label, cut in truncations(arm_mot, [mnl[3], mnl[8], mnl[9] + 5, mnl[12] + 11]):
        mot_variant('truncate', 'arm26_InverseKinematics.mot', label, lambda cut=cut: cut)
    for k in range(3):
        r = rng_for('motflip', k)
        n = [1, 4, 16][k]
        mot_variant('byteflip', 'arm26_InverseKinematics.mot', 'k%d.n%d' % (k, n), lambda r=r, n=n: flip_bytes(arm_mot, r, n))
    for k in range(3):
        r = rng_for('mottok', k)
        out, used = token_flips(arm_mot, r, [1, 2, 6][k], mnl[8])
        mot_variant('tokenflip', 'arm26_InverseKinematics.mot', 'k%d.%s' % (k, ','.join(used)), lambda out=out: out)
    mot_head = arm_mot[:mnl[9] + 1]
    for label, fn in [('value=1e300', lambda: arm_mot.replace(b'\t', b'\t1e300', 3)),
                      ('value=nan', lambda: mot_head + b'0\tnan\t1\n'),
                      ('value=1e39-degrees', lambda: mot_head + b'0\t1e39\t1\n'),
                      ('time-repeats', lambda: mot_head + b'0\t1\t1\n0\t1\t1\n'),
                      ('time-1e-30-apart', lambda: mot_head + b'0\t1\t1\n1e-30\t1\t1\n'),
                      ('unknown-column', lambda: arm_mot.replace(b'r_elbow_flex', b'r_knee_flex', 1)),
                      ('no-endheader', lambda: arm_mot.replace(b'endheader', b'endhead', 1)),
                      ('no-time-column', lambda: arm_mot.replace(b'time', b'tiem', 1)),
                      ('short-row', lambda: mot_head + b'0\t1\n'),
                      ('rows10M-tabs', lambda: mot_head + b'0' + b'\t' * 10000000 + b'1\t1\n'),
                      ('labels100000', lambda: arm_mot[:mnl[8] + 1] + b'time' + b''.join(b'\tc%d' % i for i in range(100000)) + b'\n0\t1\n')]:
        mot_variant('structure', 'arm26_InverseKinematics.mot', label, fn)

    # ---------------- TRC ----------------
    arm_names, arm_rows = read_trc_table(os.path.join(OS, 'arm26/arm26_elbow_flex.trc'))
    trc_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('solve', ['solve', '{in}', '--skeleton', '{d}/arm26.osim', '--threads', '1', '--json'], json_out=True)]
    trc_info = trc_verbs[:1]

    def trc_variant(cls, seed, label, make_bytes, verbs=None, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.trc': make_bytes(), 'arm26.osim': arm_osim}, 'in.trc', kind), verbs or trc_verbs)

    trc_variant('seed', 'arm26_elbow_flex.trc', '', lambda: arm_trc_bytes, kind='seed')
    gen_trc = trc_bytes(arm_names, arm_rows)
    trc_variant('seed', 'arm26-regenerated.trc', '', lambda: gen_trc, kind='seed')
    b = arm_trc_bytes
    nl = [m.start() for m in re.finditer(b'\n', b)]
    for label, cut in truncations(b, [nl[0], nl[1] + 3, nl[2], nl[3] + 20, nl[4], nl[6] + 7]):
        trc_variant('truncate', 'arm26_elbow_flex.trc', label, lambda cut=cut: cut,
                    trc_verbs if len(cut) in (nl[6] + 7, len(b) // 2) else trc_info)
    for k in range(3):
        r = rng_for('trcflip', k)
        n = [1, 4, 16][k]
        trc_variant('byteflip', 'arm26_elbow_flex.trc', 'k%d.n%d' % (k, n), lambda r=r, n=n: flip_bytes(b, r, n))
    for k in range(3):
        r = rng_for('trctok', k)
        out, used = token_flips(b, r, [1, 2, 6][k], nl[5])
        trc_variant('tokenflip', 'arm26_elbow_flex.trc', 'k%d.%s' % (k, ','.join(used)), lambda out=out: out)
    for label, kw in [('NumFrames=1e30', dict(num_frames='1e30')), ('NumFrames=2^31', dict(num_frames=1 << 31)),
                      ('NumFrames=-1', dict(num_frames=-1)), ('NumFrames=nan', dict(num_frames='nan')),
                      ('NumFrames=20digits', dict(num_frames='99999999999999999999')), ('NumMarkers=1e30', dict(num_markers='1e30')),
                      ('NumMarkers=2^31', dict(num_markers=1 << 31)), ('NumMarkers=-1', dict(num_markers=-1)),
                      ('NumMarkers=1000000', dict(num_markers=1000000)), ('DataRate=1e39', dict(data_rate='1e39')),
                      ('DataRate=1e-320', dict(data_rate='1e-320')), ('DataRate=nan', dict(data_rate='nan')),
                      ('DataRate=0', dict(data_rate='0')), ('DataRate=inf', dict(data_rate='inf')), ('DataRate=1e308', dict(data_rate='1e308'))]:
        trc_variant('hugecount', 'arm26-regenerated.trc', label, lambda kw=kw: trc_bytes(arm_names, arm_rows, **kw),
                    trc_verbs if label in ('NumFrames=1e30', 'NumMarkers=1e30', 'DataRate=1e-320', 'DataRate=1e308', 'NumFrames=2^31')
                    else trc_info)
    for label, v in [('1e300', b'1e300'), ('1e39', b'1e39'), ('nan', b'nan'), ('inf', b'inf'), ('-inf', b'-inf'), ('1e309', b'1e309')]:
        def mk(v=v):
            rows = [list(r) for r in arm_rows]
            rows[0][0] = v
            rows[len(rows) // 2][4] = v
            return trc_bytes(arm_names, rows)
        trc_variant('nonfinite', 'arm26-regenerated.trc', 'coord=' + label, mk)

        def mk_all(v=v):
            return trc_bytes(arm_names, [[v] * len(r) for r in arm_rows])
        if label in ('1e300', '1e39'):
            trc_variant('nonfinite', 'arm26-regenerated.trc', 'all-coords=' + label, mk_all)
    for label, nb in [('latin1', b'r_acromi\xf3n'), ('ff-fe', b'\xff\xfe'), ('truncated-utf8', b'ab\xe2\x82')]:
        trc_variant('utf8', 'arm26-regenerated.trc', 'marker.name=' + label,
                    lambda nb=nb: trc_bytes(arm_names, arm_rows, name_bytes=[nb] + [n.encode() for n in arm_names[1:]]))
    trc_variant('utf8', 'arm26-regenerated.trc', 'units=latin1', lambda: trc_bytes(arm_names, arm_rows, units=b'\xb5m'))

    def trc_million():
        n = 1000000
        names = [b'M%d' % i for i in range(n)]
        head = trc_bytes(['a'], [], num_frames=1, num_markers=n).split(b'\n')[:3]
        out = b'\n'.join(head) + b'\n' + b'Frame#\tTime\t' + b'\t\t\t'.join(names) + b'\t\t\n'
        out += b'\t\tX1\tY1\tZ1\n\n'
        out += b'1\t0\t' + b'1\t2\t3\t' * 3 + b'\t' * (3 * (n - 3)) + b'\n'
        return out
    trc_variant('hugechain', 'constructed.trc', 'markers1000000', trc_million)
    trc_variant('hugechain', 'constructed.trc', 'tabs10M', lambda: trc_bytes(arm_names, arm_rows[:2]) + b'3\t0.1' + b'\t' * 10000000 + b'\n',
                trc_info)
    for label, fn in [('duplicate-names', lambda: trc_bytes([arm_names[0]] * 3, arm_rows)),
                      ('cr-only', lambda: gen_trc.replace(b'\n', b'\r')),
                      ('time-decreasing', lambda: re.sub(rb'\n(\d+)\t([0-9.e-]+)\t', lambda m: b'\n%s\t%g\t' % (m.group(1), -float(m.group(2))), gen_trc)),
                      ('short-rows', lambda: re.sub(rb'\t[^\t\n]+\t\n', b'\n', gen_trc)),
                      ('long-rows', lambda: gen_trc.replace(b'\t\n', b'\t1\t2\t3\t4\t5\t6\n')),
                      ('header-only', lambda: b'\n'.join(gen_trc.split(b'\n')[:5]) + b'\n'),
                      ('no-names', lambda: trc_bytes([], []))]:
        trc_variant('structure', 'arm26-regenerated.trc', label, fn)

    # ---------------- C3D ----------------
    arm_frames = [[tuple(r[3 * i:3 * i + 3]) for i in range(len(arm_names))] for r in arm_rows]
    c3d_verbs = [verb('info', ['info', '{in}', '--json'], json_out=True),
                 verb('solve', ['solve', '{in}', '--skeleton', '{d}/arm26.osim', '--threads', '1', '--json'], json_out=True)]
    c3d_info = c3d_verbs[:1]

    def c3d_variant(cls, seed, label, make_bytes, verbs=None, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.c3d': make_bytes(), 'arm26.osim': arm_osim}, 'in.c3d', kind), verbs or c3d_verbs)

    synth = c3d_build(arm_names, arm_frames)
    synth_int = c3d_build(arm_names, arm_frames, use_float=False, int_scale=0.1)
    c3d_variant('seed', 'arm26-float.c3d', '', lambda: synth, kind='seed')
    c3d_variant('seed', 'arm26-int16.c3d', '', lambda: synth_int, kind='seed')
    real_c3d = {}
    for s in ['Optotrak.c3d', 'FP_Type3.c3d', 'read_NOTworking2.c3d']:
        real_c3d[s] = rd(os.path.join(M, 'c3d', s))
        c3d_variant('seed', s, '', lambda s=s: real_c3d[s], c3d_info, kind='seed')
    for s, b, vs in [('arm26-float.c3d', synth, c3d_verbs), ('Optotrak.c3d', real_c3d['Optotrak.c3d'], c3d_info),
                     ('arm26-int16.c3d', synth_int, c3d_info)]:
        if s != 'arm26-int16.c3d':
            for label, cut in truncations(b, [256, 512, 515, 520, 600, 1024, 1100]):
                c3d_variant('truncate', s, label, lambda cut=cut: cut, vs if len(cut) in (len(b) // 2, len(b) - 1) else c3d_info)
        for k in range(6):
            r = rng_for('c3dflip', s, k)
            n = [1, 2, 4, 1, 2, 4][k]
            lo, hi, where = [(0, 512, 'header'), (0, 512, 'header'), (512, 1024, 'params'), (512, 1024, 'params'),
                             (0, len(b), 'any'), (1024, len(b), 'data')][k]
            c3d_variant('byteflip', s, '%s%d.n%d' % (where, k, n), lambda b=b, r=r, n=n, lo=lo, hi=hi: flip_bytes(b, r, n, lo, hi), vs)
    for label, kw in [
        ('header.points=65535', dict(header={'points': 65535}, drop=('USED',))),
        ('POINT:USED=-1', dict(params={'USED': (2, [], struct.pack('<h', -1))})),
        ('POINT:USED=32767', dict(params={'USED': (2, [], struct.pack('<h', 32767))})),
        ('header.analog=65535', dict(header={'analog': 65535})),
        ('header.frames=1..65535', dict(header={'last': 65535})),
        ('header.first>last', dict(header={'first': 65535, 'last': 1}, drop=('FRAMES',))),
        ('POINT:FRAMES=float(1e8-1)', dict(params={'FRAMES': (4, [], struct.pack('<f', 99999999.0))})),
        ('POINT:FRAMES=float(1e9)', dict(params={'FRAMES': (4, [], struct.pack('<f', 1e9))})),
        ('POINT:FRAMES=float(2^31)', dict(params={'FRAMES': (4, [], struct.pack('<f', 2.0 ** 31))})),
        ('POINT:FRAMES=float(nan)', dict(params={'FRAMES': (4, [], struct.pack('<f', float('nan')))})),
        ('POINT:FRAMES=int16(-1)', dict(params={'FRAMES': (2, [], struct.pack('<h', -1))})),
        ('header.data_start=65535', dict(header={'data_start': 65535})),
        ('header.data_start=0', dict(header={'data_start': 0})),
        ('header.param_block=255', dict(header={'param_block': 255})),
        ('header.param_block=0', dict(header={'param_block': 0})),
        ('param_blocks=255', dict(param_blocks=255)),
        ('param_blocks=0', dict(param_blocks=0)),
        ('param.dims=255x255x255', dict(extra=[(1, b'BIG', 4, [255, 255, 255], b'\0' * 16)])),
        ('param.dims=7-of-255', dict(extra=[(1, b'BIG', 4, [255] * 7, b'\0' * 16)])),
        ('LABELS.dims=255x255', dict(params={'LABELS': (-1, [255, 255], b'x' * 64)})),
        ('LABELS.dims=0x3', dict(params={'LABELS': (-1, [0, 3], b'')})),
        ('param.type=3', dict(extra=[(1, b'ODD', 3, [], b'\0' * 3)])),
        ('param.type=-4', dict(extra=[(1, b'ODD', -4, [2], b'\0' * 8)])),
        ('POINT:SCALE=nan', dict(params={'SCALE': (4, [], struct.pack('<f', float('nan')))}, use_float=False)),
        ('POINT:SCALE=3e38', dict(params={'SCALE': (4, [], struct.pack('<f', 3e38))}, use_float=False)),
        ('header.scale=nan-no-param', dict(header={'scale': float('nan')}, drop=('SCALE',))),
        ('POINT:RATE=1e39', dict(params={'RATE': (4, [], struct.pack('<f', float('inf')))})),
        ('POINT:RATE=1e-45', dict(params={'RATE': (4, [], struct.pack('<f', 1e-45))})),
        ('header.rate=0-no-param', dict(header={'rate': 0.0}, drop=('RATE',))),
        ('header.rate=nan-no-param', dict(header={'rate': float('nan')}, drop=('RATE',))),
        ('header.magic=0', dict(header={'magic': 0})),
        ('LABELS2-LABELS99', dict(extra=[(1, b'LABELS%d' % k, -1, [4, 255], b'ABCD' * 255) for k in range(2, 100)])),
    ]:
        c3d_variant('hugecount', 'arm26-float.c3d', label, lambda kw=kw: c3d_build(arm_names, arm_frames, **{'use_float': True, **kw}),
                    c3d_verbs if label in ('POINT:RATE=1e-45', 'POINT:FRAMES=float(1e8-1)', 'header.frames=1..65535', 'POINT:USED=32767',
                                           'header.points=65535', 'LABELS2-LABELS99', 'POINT:SCALE=3e38', 'header.analog=65535')
                    else c3d_info)
    for label, val in [('nan', float('nan')), ('inf', float('inf')), ('3e38', 3e38), ('-3e38', -3e38), ('1e30', 1e30)]:
        def mk(val=val):
            fr = [list(f) for f in arm_frames]
            fr[0][0] = (val, val, val)
            fr[len(fr) // 2][1] = (val, 0.0, 0.0)
            return c3d_build(arm_names, fr)
        c3d_variant('nonfinite', 'arm26-float.c3d', 'coord=' + label, mk)
    c3d_variant('nonfinite', 'arm26-float.c3d', 'all-coords=3e38', lambda: c3d_build(arm_names, [[(3e38, 3e38, 3e38)] * 3 for _ in arm_frames]))
    for label, lb in [('latin1', b'r_acromi\xf3n'), ('ff-fe', b'\xff\xfe'), ('nul-inside', b'ab\0cd'), ('truncated-utf8', b'ab\xe2\x82')]:
        c3d_variant('utf8', 'arm26-float.c3d', 'label=' + label,
                    lambda lb=lb: c3d_build(arm_names, arm_frames, label_bytes=[lb] + [n.encode() for n in arm_names[1:]]))
    c3d_variant('utf8', 'arm26-float.c3d', 'units=latin1', lambda: c3d_build(arm_names, arm_frames, units=b'\xb5m'))
    c3d_variant('utf8', 'arm26-float.c3d', 'group-name=latin1',
                lambda: c3d_build(arm_names, arm_frames, extra=[(-2, b'GR\xdcPPE', 0, [], b''), (2, b'X\xe9', 2, [], b'\0\0')]))

    def c3d_records(b, what):
        bb = bytearray(b)
        # the first record after the 4-byte section header is the POINT group: its `next` field
        at = 512 + 4
        nl = abs(struct.unpack_from('<b', bb, at)[0])
        off = at + 2 + nl
        if what == 'group.next=1':
            struct.pack_into('<h', bb, off, 1)
        elif what == 'group.next=-32768':
            struct.pack_into('<h', bb, off, -32768)
        elif what == 'group.next=32767':
            struct.pack_into('<h', bb, off, 32767)
        elif what == 'name_len=127':
            struct.pack_into('<b', bb, at, 127)
        elif what == 'name_len=-128':
            struct.pack_into('<b', bb, at, -128)
        elif what == 'processor=87':
            bb[515] = 87
        elif what == 'processor=DEC':
            bb[515] = 85
        elif what == 'processor=MIPS':
            bb[515] = 86
        return bytes(bb)
    for what in ['group.next=1', 'group.next=-32768', 'group.next=32767', 'name_len=127', 'name_len=-128', 'processor=87',
                 'processor=DEC', 'processor=MIPS']:
        c3d_variant('structure', 'arm26-float.c3d', what, lambda what=what: c3d_records(synth, what),
                    c3d_verbs if what.startswith('processor') else c3d_info)

    # ---------------- bone-map JSON (retarget --map) ----------------
    bm_bvh = bvh_seeds['cmu01_01_f20.bvh']
    bm_names = [l.split()[1] for l in bm_bvh.decode().split('\n') if l.split()[:1] in (['ROOT'], ['JOINT'])]
    bm_map = json.dumps({'map': {n: n for n in bm_names}}, indent=1).encode()
    bm_verbs = [verb('retarget', ['retarget', '{d}/src.bvh', '--onto', '{d}/src.bvh', '--map', '{in}', '--out', '{d}/OUT.glb',
                                  '--json'], ['OUT.glb'], json_out=True)]

    def bm_variant(cls, seed, label, make_bytes, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.json': make_bytes(), 'src.bvh': bm_bvh}, 'in.json', kind), bm_verbs)

    bm_variant('seed', 'cmu-self-map.json', '', lambda: bm_map, kind='seed')
    for label, cut in truncations(bm_map, [1, 2]):
        bm_variant('truncate', 'cmu-self-map.json', label, lambda cut=cut: cut)
    for k in range(3):
        r = rng_for('bmflip', k)
        bm_variant('byteflip', 'cmu-self-map.json', 'k%d.n%d' % (k, [1, 3, 9][k]), lambda r=r, k=k: flip_bytes(bm_map, r, [1, 3, 9][k]))
    bm_variant('structure', 'cmu-self-map.json', 'nested-deep', lambda: b'{"map": ' + nested(100000, 'array') + b'}')
    bm_variant('structure', 'cmu-self-map.json', 'target-twice',
               lambda: json.dumps({'map': {'LeftArm': 'Hips', 'RightArm': 'Hips'}}).encode())
    bm_variant('structure', 'cmu-self-map.json', 'not-strings', lambda: json.dumps({'map': {'Hips': 3}}).encode())
    bm_variant('structure', 'cmu-self-map.json', 'long-name',
               lambda: json.dumps({'map': {'H' * 1000000: 'Hips'}}).encode())
    bm_variant('structure', 'cmu-self-map.json', 'empty', lambda: b'{"map": {}}')

    # ---------------- marker-set JSON ----------------
    arm_set = {'markers': [{'name': 'r_acromion', 'joint': 'base', 'offset': [-0.01256, 0.04, 0.17]},
                           {'name': 'r_humerus_epicondyle', 'joint': 'r_humerus', 'offset': [0.005, -0.2904, 0.03]},
                           {'name': 'r_radius_styloid', 'joint': 'r_ulna_radius_hand', 'offset': [-0.0011, -0.23559, 0.0943]}]}
    arm_set_bytes = json.dumps(arm_set, indent=1).encode()
    ms_verbs = [verb('solve', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--markerset', '{in}', '--threads', '1',
                               '--json'], json_out=True)]

    def ms_variant(cls, seed, label, make_bytes, kind='normal', verbs=None):
        add(Variant(cls, seed, label, lambda: {'in.json': make_bytes(), 'arm26.osim': arm_osim, 'arm26.trc': arm_trc_bytes}, 'in.json',
                    kind), verbs or ms_verbs)

    ms_variant('seed', 'arm26-set.json', '', lambda: arm_set_bytes, kind='seed')
    # the repository's CMU sets, against the CMU skeleton (first frames) and markers made from the arm take
    cmu_set = rd(os.path.join(REPO, 'data/markersets/cmu41_subject01.json'))
    cmu_tmpl = rd(os.path.join(REPO, 'data/markersets/cmu41_template.json'))
    cmu_names = [m['name'] for m in json.loads(cmu_set)['markers']]
    cmu_bvh = bvh_seeds['cmu01_01_f20.bvh']
    # The markers where the subject set puts them on the skeleton at rest (joint frames are
    # world-aligned there), swaying by 2 mm: a take the skeleton fits, as a solve must see one.
    rest = {}
    stack = []
    for line in cmu_bvh.decode().split('\n'):
        t = line.split()
        if not t:
            continue
        if t[0] in ('ROOT', 'JOINT'):
            stack.append([t[1], None])
        elif t[0] == 'End':
            stack.append([stack[-1][0] + '_end', None])
        elif t[0] == 'OFFSET':
            parent = next((j for j in reversed(stack[:-1]) if j[1] is not None), None)
            o = [float(v) for v in t[1:4]]
            stack[-1][1] = [a + b for a, b in zip(parent[1] if parent else [0, 0, 0], o)]
            rest[stack[-1][0]] = stack[-1][1]
        elif t[0] == '}':
            stack.pop()
        elif t[0] == 'MOTION':
            break
    cmu_unit_mm = 25.4 / 0.45
    base_pts = [tuple(cmu_unit_mm * (a + b) for a, b in zip(rest[m['joint']], m['offset']))
                for m in json.loads(cmu_set)['markers']]
    cmu_rows = [[c + 2 * math.sin(f / 10.0 + i) for i, p in enumerate(base_pts) for c in p] for f in range(30)]
    cmu_trc = trc_bytes(cmu_names, cmu_rows, units='mm')
    cmu_verbs = [verb('solve', ['solve', '{d}/cmu.trc', '--skeleton', '{d}/cmu.bvh', '--markerset', '{in}', '--skeleton-units',
                                '0.0564444', '--threads', '1', '--json'], json_out=True)]

    def cmu_variant(cls, seed, label, make_bytes, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.json': make_bytes(), 'cmu.bvh': cmu_bvh, 'cmu.trc': cmu_trc}, 'in.json', kind),
            cmu_verbs)

    cmu_variant('seed', 'cmu41_subject01.json', '', lambda: cmu_set, kind='seed')
    for label, cut in truncations(cmu_set, [1, 2]):
        cmu_variant('truncate', 'cmu41_subject01.json', label, lambda cut=cut: cut)
    for k in range(2):
        r = rng_for('cmuflip', k)
        cmu_variant('byteflip', 'cmu41_subject01.json', 'k%d.n%d' % (k, 1 + 3 * k), lambda r=r, k=k: flip_bytes(cmu_set, r, 1 + 3 * k))
    r = rng_for('cmutmpl')
    cmu_variant('digitflip', 'cmu41_template.json', 'k0.n4', lambda r=r: digit_flips(cmu_tmpl, r, 4))
    for label, cut in truncations(arm_set_bytes):
        ms_variant('truncate', 'arm26-set.json', label, lambda cut=cut: cut)
    for k in range(3):
        r = rng_for('msflip', k)
        ms_variant('byteflip', 'arm26-set.json', 'k%d.n%d' % (k, [1, 3, 9][k]), lambda r=r, k=k: flip_bytes(arm_set_bytes, r, [1, 3, 9][k]))

    def ms_mod(fn):
        d = copy.deepcopy(arm_set)
        raw = fn(d)
        raw = raw if isinstance(raw, dict) else {}
        t = json.dumps(d).encode()
        for k, v in raw.items():
            t = t.replace(json.dumps(k).encode(), v)
        return t
    for kind in ['[', '{']:
        ms_variant('deepnest', 'arm26-set.json', 'markers[0].extra%s20000' % kind,
                   lambda kind=kind: ms_mod(lambda d: (d['markers'][0].__setitem__('extra', '@@D@@'), {'@@D@@': nested(20000, kind)})[1]))
        ms_variant('deepnest', 'arm26-set.json', 'top%s20000' % kind, lambda kind=kind: nested(20000, kind))
        ms_variant('deepnest', 'arm26-set.json', 'offset%s20000' % kind,
                   lambda kind=kind: ms_mod(lambda d: (d['markers'][0].__setitem__('offset', '@@D@@'), {'@@D@@': nested(20000, kind)})[1]))
    for label, key, tok in [('offset=NaN', 'offset', b'NaN'), ('offset=Infinity', 'offset', b'Infinity'), ('offset=1e400', 'offset', b'1e400'),
                            ('offset=-1e400', 'offset', b'-1e400'), ('weight=1e400', 'weight', b'1e400'), ('weight=NaN', 'weight', b'NaN'),
                            ('guess=1e400', 'guess', b'1e400')]:
        def fn(d, key=key, tok=tok):
            if key == 'weight':
                d['markers'][1]['weight'] = '@@T@@'
            else:
                d['markers'][1][key] = ['@@T@@', 0, 0]
                if key == 'guess':
                    d['markers'][1].pop('offset')
            return {'@@T@@': tok}
        ms_variant('nonfinite', 'arm26-set.json', label, lambda fn=fn: ms_mod(fn))
    for label, fn in [('offset=1e300', lambda d: d['markers'][1].__setitem__('offset', [1e300, 0, 0])),
                      ('offset=1e39', lambda d: d['markers'][1].__setitem__('offset', [1e39, 0, 0])),
                      ('weight=1e308', lambda d: d['markers'][1].__setitem__('weight', 1e308)),
                      ('weight=1e-320', lambda d: [m.__setitem__('weight', 1e-320) for m in d['markers']]),
                      ('weight=0-all', lambda d: [m.__setitem__('weight', 0) for m in d['markers']]),
                      ('weight=-1', lambda d: d['markers'][1].__setitem__('weight', -1)),
                      ('guess=1e300', lambda d: (d['markers'][1].pop('offset'), d['markers'][1].__setitem__('guess', [1e300, 0, 0]))),
                      ('offset=2-numbers', lambda d: d['markers'][1].__setitem__('offset', [0, 0])),
                      ('offset=strings', lambda d: d['markers'][1].__setitem__('offset', ['0', '0', '0'])),
                      ('offset=2^64', lambda d: d['markers'][1].__setitem__('offset', [1 << 64, 0, 0])),
                      ('weight=2^64', lambda d: d['markers'][1].__setitem__('weight', 1 << 64))]:
        ms_variant('nonfinite', 'arm26-set.json', label, lambda fn=fn: ms_mod(fn))
    for label, bs in BADSTR[:4]:
        ms_variant('utf8', 'arm26-set.json', 'name=' + label,
                   lambda bs=bs: ms_mod(lambda d: (d['markers'][0].__setitem__('name', '@@N@@'), {'@@N@@': bs})[1]))
        ms_variant('utf8', 'arm26-set.json', 'joint=' + label,
                   lambda bs=bs: ms_mod(lambda d: (d['markers'][0].__setitem__('joint', '@@N@@'), {'@@N@@': bs})[1]))
    for label, fn in [('markers100000', lambda d: d['markers'].extend(
            {'name': 'x%d' % i, 'joint': 'r_humerus', 'offset': [0, 0, 0]} for i in range(100000))),
                      ('duplicate', lambda d: d['markers'].append(dict(d['markers'][0]))),
                      ('empty', lambda d: d.__setitem__('markers', [])),
                      ('markers=object', lambda d: d.__setitem__('markers', {'a': 1})),
                      ('unknown-joint', lambda d: d['markers'][0].__setitem__('joint', 'nope')),
                      ('no-match', lambda d: [m.__setitem__('name', m['name'] + '_x') for m in d['markers']])]:
        # a set that matches none of the markers is a mismatch of two inputs: naming either is fine
        ms_variant('structure', 'arm26-set.json', label, lambda fn=fn: ms_mod(fn),
                   verbs=[dict(ms_verbs[0], names=['arm26.trc'])] if label == 'no-match' else None)

    # ---------------- IK-task XML ----------------
    arm_tasks = tasks_xml([(b'r_acromion', b'1'), (b'r_humerus_epicondyle', b'2'), (b'r_radius_styloid', b'1')])
    hamner_tasks = rd(os.path.join(OS, 'hamner_running/Tasks_IK.xml'))
    gait_setup = rd(os.path.join(OS, 'gait2354_walk/subject01_Setup_IK.xml'))
    ik_verbs = [verb('solve', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ik-tasks', '{in}', '--threads', '1', '--json'],
                     json_out=True)]

    def tk_variant(cls, seed, label, make_bytes, kind='normal'):
        add(Variant(cls, seed, label, lambda: {'in.xml': make_bytes(), 'arm26.osim': arm_osim, 'arm26.trc': arm_trc_bytes}, 'in.xml', kind),
            ik_verbs)

    tk_variant('seed', 'arm26-tasks.xml', '', lambda: arm_tasks, kind='seed')
    tk_variant('seed', 'Tasks_IK.xml', '', lambda: hamner_tasks, kind='seed')
    tk_variant('seed', 'subject01_Setup_IK.xml', '', lambda: gait_setup, kind='seed')
    for s, b in [('arm26-tasks.xml', arm_tasks), ('Tasks_IK.xml', hamner_tasks)]:
        for label, cut in truncations(b):
            tk_variant('truncate', s, label, lambda cut=cut: cut)
        for k in range(2):
            r = rng_for('tkflip', s, k)
            tk_variant('byteflip', s, 'k%d.n%d' % (k, [2, 8][k]), lambda b=b, r=r, k=k: flip_bytes(b, r, [2, 8][k]))
    tk_variant('deepnest', 'arm26-tasks.xml', 'elements20000', lambda: tasks_xml([(b'r_acromion', b'1')], b'<a>' * 20000 + b'</a>' * 20000))
    tk_variant('deepnest', 'arm26-tasks.xml', 'unclosed20000', lambda: tasks_xml([(b'r_acromion', b'1')], b'<a>' * 20000))
    for label, w in [('1e400', b'1e400'), ('nan', b'nan'), ('inf', b'inf'), ('-1', b'-1'), ('1e308', b'1e308'), ('1e-320', b'1e-320'),
                     ('two-numbers', b'1 2'), ('empty', b'')]:
        tk_variant('nonfinite', 'arm26-tasks.xml', 'weight=' + label,
                   lambda w=w: tasks_xml([(b'r_acromion', b'1'), (b'r_humerus_epicondyle', w), (b'r_radius_styloid', b'1')]))
    tk_variant('nonfinite', 'arm26-tasks.xml', 'all-weights=1e308',
               lambda: tasks_xml([(b'r_acromion', b'1e308'), (b'r_humerus_epicondyle', b'1e308'), (b'r_radius_styloid', b'1e308')]))
    for label, nm in [('latin1', b'r_acromi\xf3n'), ('ref-surrogate', b'&#xD800;'), ('ff-fe', b'\xff\xfe')]:
        tk_variant('utf8', 'arm26-tasks.xml', 'name=' + label,
                   lambda nm=nm: tasks_xml([(nm, b'1'), (b'r_humerus_epicondyle', b'1'), (b'r_radius_styloid', b'1')]))
    tk_variant('hugechain', 'arm26-tasks.xml', 'tasks100000', lambda: tasks_xml([(b't%d' % i, b'1') for i in range(100000)]))
    tk_variant('structure', 'arm26-tasks.xml', 'no-tasks', lambda: tasks_xml([]))
    tk_variant('structure', 'arm26-tasks.xml', 'apply=maybe', lambda: arm_tasks.replace(b'<apply>true</apply>', b'<apply>maybe</apply>', 1))

    # ---------------- OBJ (cage) ----------------
    mesh_obj = obj_bytes(OCTA_V, OCTA_F)
    cage_obj = obj_bytes(CUBE_V, CUBE_F)
    cage2_obj = obj_bytes([(1.5 * x + 0.2, y, z) for x, y, z in CUBE_V], CUBE_F)

    def cage_verbs(extra=(), label=''):
        base = ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage', '{d}/cage2.obj', '--out', '{d}/OUT.obj']
        return [verb('cage.mvc' + label, base + list(extra), ['OUT.obj']),
                verb('cage.green' + label, base + ['--method', 'green'] + list(extra), ['OUT.obj'])]

    def cage_variant(cls, which, label, make_bytes, kind='normal', verbs=None):
        if verbs is None and cls not in ('nonfinite', 'structure', 'hugechain'):
            verbs = cage_verbs()[:1]
        def make():
            f = {'mesh.obj': mesh_obj, 'cage.obj': cage_obj, 'cage2.obj': cage2_obj}
            if which:
                f[which] = make_bytes()
            return f
        add(Variant(cls, which or 'cube', label, make, which or 'mesh.obj', kind), verbs or cage_verbs())

    cage_variant('seed', None, '', None, kind='seed',
                 verbs=cage_verbs() + [verb('cage.weights', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage',
                                                             '{d}/cage2.obj', '--out', '{d}/OUT.obj', '--weights-out', '{d}/W.bin'],
                                            ['OUT.obj', 'W.bin']),
                                       verb('cage.rig', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--out', '{d}/RIG.glb'], ['RIG.glb'])])
    for which, b in [('mesh.obj', mesh_obj), ('cage.obj', cage_obj), ('cage2.obj', cage2_obj)]:
        for label, cut in truncations(b):
            cage_variant('truncate', which, label, lambda cut=cut: cut)
        for k in range(2):
            r = rng_for('objflip', which, k)
            cage_variant('byteflip', which, 'k%d.n%d' % (k, [1, 6][k]), lambda b=b, r=r, k=k: flip_bytes(b, r, [1, 6][k]))
        r = rng_for('objtok', which)
        out, used = token_flips(b, r, 3)
        cage_variant('tokenflip', which, ','.join(used), lambda out=out: out)
        for label, line in [('f=99999999999', b'f 1 2 99999999999\n'), ('f=-99999999999', b'f 1 2 -99999999999\n'),
                            ('f=2^63', b'f 1 2 9223372036854775808\n'), ('f=-2^63', b'f 1 2 -9223372036854775808\n'),
                            ('f=0', b'f 0 0 0\n'), ('f=1/2^40/3', b'f 1/1099511627776/1 2 3\n')]:
            cage_variant('hugecount', which, label, lambda b=b, line=line: b + line)
        for label, vline in [('v=1e300', b'v 1e300 0 0\n'), ('v=1e39', b'v 1e39 0 0\n'), ('v=nan', b'v nan 0 0\n'), ('v=inf', b'v inf 0 0\n'),
                             ('v=1e309', b'v 1e309 0 0\n')]:
            cage_variant('nonfinite', which, label, lambda b=b, vline=vline: re.sub(rb'^v [^\n]*\n', vline, b, count=1, flags=re.M))
        cage_variant('utf8', which, 'o=latin1', lambda b=b: b'o Gel\xe9nk\ng \xff\xfe\n' + b)
    cage_variant('nonfinite', 'mesh.obj', 'all-v=1e300', lambda: obj_bytes([(1e300 * x, 1e300 * y, 1e300 * z) for x, y, z in OCTA_V], OCTA_F))
    cage_variant('nonfinite', 'cage.obj', 'scaled=1e150', lambda: obj_bytes([(1e150 * x, 1e150 * y, 1e150 * z) for x, y, z in CUBE_V], CUBE_F))
    cage_variant('nonfinite', 'cage2.obj', 'scaled=1e300', lambda: obj_bytes([(1e300 * x, y, z) for x, y, z in CUBE_V], CUBE_F))
    cage_variant('hugechain', 'mesh.obj', 'polygon100000',
                 lambda: b''.join(b'v %r %r 0\n' % (0.5 * math.cos(2 * math.pi * i / 100000), 0.5 * math.sin(2 * math.pi * i / 100000))
                                  for i in range(100000)) + b'f ' + b' '.join(b'%d' % (i + 1) for i in range(100000)) + b'\n')
    cage_variant('hugechain', 'mesh.obj', 'continuations100000', lambda: mesh_obj + b'v 0 0 \\\n' * 100000 + b'0\n')
    cage_variant('hugechain', 'mesh.obj', 'line10MB', lambda: mesh_obj + b'# ' + b'x' * 10000000 + b'\nv 0 0 0 ' + b'1 ' * 1000000 + b'\n')
    cage_variant('hugechain', 'mesh.obj', 'vertices300000', lambda: b'v 0.1 0.1 0.1\n' * 300000)
    for label, fn in [('open', lambda: obj_bytes(CUBE_V, CUBE_F[:-1])), ('flipped-face', lambda: obj_bytes(CUBE_V, [CUBE_F[0][::-1]] + CUBE_F[1:])),
                      ('degenerate', lambda: obj_bytes(CUBE_V, CUBE_F + [(0, 0, 1)])), ('duplicate-face', lambda: obj_bytes(CUBE_V, CUBE_F + [CUBE_F[0]])),
                      ('inside-out', lambda: obj_bytes(CUBE_V, [f[::-1] for f in CUBE_F])), ('no-faces', lambda: obj_bytes(CUBE_V, [])),
                      ('all-vertices-equal', lambda: obj_bytes([(0, 0, 0)] * 8, CUBE_F)), ('nul-bytes', lambda: cage_obj.replace(b' ', b'\0'))]:
        cage_variant('structure', 'cage.obj', label, fn)
    cage_variant('structure', 'cage2.obj', 'fewer-vertices', lambda: obj_bytes(CUBE_V[:7], CUBE_F[:6]))
    cage_variant('structure', 'cage2.obj', 'other-faces', lambda: obj_bytes(CUBE_V, CUBE_F[1:] + [CUBE_F[0][::-1]]))
    cage_variant('structure', 'mesh.obj', 'outside-cage', lambda: obj_bytes([(5 * x, 5 * y, 5 * z) for x, y, z in OCTA_V], OCTA_F))
    cage_variant('structure', 'mesh.obj', 'on-cage-vertex', lambda: obj_bytes([(1, 1, 1)] + OCTA_V[1:], OCTA_F))

    # ---------------- hostile option values ----------------
    opt = []
    bvh_in = {'in.bvh': sx}
    skin = {'in.gltf': gltf_bytes(*seeds['SimpleSkin.gltf'])}
    tri = {'in.gltf': gltf_bytes(*seeds['AnimatedTriangle.gltf'])}
    rig = {'in.glb': gltf_bytes(*seeds['RiggedFigure.glb'])}
    for label, files, main, argv, names, usage in [
        ('pose--time=1e39--loop', tri, 'in.gltf', ['pose', '{in}', '--time', '1e39', '--loop', '--json'], ['--time'], False),
        ('info--amc-fps=0', 'amc', 'in_01.amc', ['info', '{in}', '--amc-fps', '0'], ['--amc-fps'], True),
        ('info--amc-fps=nan', 'amc', 'in_01.amc', ['info', '{in}', '--amc-fps', 'nan'], ['--amc-fps'], True),
        ('pose--amc-fps=1e300', 'amc', 'in_01.amc', ['pose', '{in}', '--amc-fps', '1e300', '--frame', '1', '--json'], ['--amc-fps'], True),
        ('convert--amc-fps=1e6', 'amc', 'in_01.amc', ['convert', '{in}', '{d}/OUT.bvh', '--amc-fps', '1e6'], ['--amc-fps'], False),
        ('pose--time=-1e39--loop', skin, 'in.gltf', ['pose', '{in}', '--time', '-1e39', '--loop', '--json'], ['--time'], False),
        ('pose--time=1e30--loop', tri, 'in.gltf', ['pose', '{in}', '--time', '1e30', '--loop', '--json'], ['--time'], False),
        ('pose--time=3.4e38--loop', tri, 'in.gltf', ['pose', '{in}', '--time', '3.4e38', '--loop', '--json'], ['--time'], False),
        ('pose--time=1e39', tri, 'in.gltf', ['pose', '{in}', '--time', '1e39', '--json'], ['--time'], False),
        ('pose--time=1e39--loop', bvh_in, 'in.bvh', ['pose', '{in}', '--time', '1e39', '--loop', '--json'], ['--time'], False),
        ('pose--frame=2^31-1', bvh_in, 'in.bvh', ['pose', '{in}', '--frame', '2147483647', '--json'], ['--frame'], False),
        ('pose--frame=2^31-1--loop', bvh_in, 'in.bvh', ['pose', '{in}', '--frame', '2147483647', '--loop', '--json'], ['--frame'], False),
        ('pose--time=nan', tri, 'in.gltf', ['pose', '{in}', '--time', 'nan', '--json'], ['--time'], True),
        ('pose--clip=2^40', tri, 'in.gltf', ['pose', '{in}', '--clip', '1099511627776', '--time', '0', '--json'], ['--clip', '1099511627776'], False),
        ('pose--clip=-1', tri, 'in.gltf', ['pose', '{in}', '--clip', '-1', '--time', '0', '--json'], ['--clip', '-1'], False),
        ('convert--scale=nan', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.glb', '--scale', 'nan'], ['--scale'], True),
        ('convert--scale=nan.bvh', skin, 'in.gltf', ['convert', '{in}', '{d}/OUT.bvh', '--scale', 'nan'], ['--scale'], True),
        ('convert--scale=1e39', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.glb', '--scale', '1e39'], ['--scale'], True),
        ('convert--scale=1e-46', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--scale', '1e-46'], ['--scale'], True),
        ('convert--scale=inf', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.glb', '--scale', 'inf'], ['--scale'], True),
        ('convert--fps=1e7', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--fps', '1e7'], ['--fps'], True),
        ('convert--fps=1e7.gltf', skin, 'in.gltf', ['convert', '{in}', '{d}/OUT.bvh', '--fps', '1e7'], ['--fps'], True),
        ('convert--fps=1e300', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--fps', '1e300'], ['--fps'], True),
        ('convert--fps=1e-300', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--fps', '1e-300'], ['--fps'], True),
        ('convert--fps=nan', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--fps', 'nan'], ['--fps'], True),
        ('convert--start=1e39--end=1e39', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--start', '1e39', '--end', '1e39'], ['--start', '--end'], True),
        ('convert--start=nan', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--start', 'nan'], ['--start'], True),
        ('convert--start=-1e39--end=1e39', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--start', '-1e39', '--end', '1e39'], ['--start'], True),
        ('convert--euler=XXX', bvh_in, 'in.bvh', ['convert', '{in}', '{d}/OUT.bvh', '--euler', 'XXX'], ['--euler', 'XXX'], True),
        ('ik--target=1e160', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--json'], ['--target'], False),
        ('ik--target=1e160.glb', rig, 'in.glb', ['ik', '{in}', '--target', 'arm_joint_L_3=1e160,0,0', '--json'], ['--target'], False),
        ('ik--target=1e300--out', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e300,1e300,0', '--json', '--out', '{d}/OUT.bvh'], ['--target'], False),
        ('ik--target=1e39', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e39,0,0', '--json'], ['--target'], False),
        ('ik--target=nan', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=nan,0,0', '--json'], ['--target'], False),
        ('ik--target=quat0', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1,0,0,0,0,0,0', '--json'], ['--target'], False),
        ('ik--target=quat1e300', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1,0,0,1e300,1e300,0,0', '--json'], ['--target'], False),
        ('ik--target=4-numbers', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1,0,0,1', '--json'], ['--target'], False),
        ('ik--target=empty-joint', bvh_in, 'in.bvh', ['ik', '{in}', '--target', '=1,0,0', '--json'], ['--target'], False),
        ('ik--target=1e160-all-solvers', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--solver', 'fabrik', '--json'], ['--target'], False),
        ('ik--target=1e160-ccd', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--solver', 'ccd', '--json'], ['--target'], False),
        ('ik--target=1e160-jt', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--solver', 'jt', '--json'], ['--target'], False),
        ('ik--target=1e160-gd', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--solver', 'gd', '--json'], ['--target'], False),
        ('ik--target=1e160-two-bone', bvh_in, 'in.bvh', ['ik', '{in}', '--target', 'child3=1e160,0,0', '--solver', 'two-bone', '--json'], ['--target'], False),
        ('ik--time=1e39', bvh_in, 'in.bvh', ['ik', '{in}', '--time', '1e39', '--target', 'child3=1,0,0', '--json'], ['--time'], False),
        ('render--time=1e39', skin, 'in.gltf', ['render', '{in}', '--time', '1e39', '--out', '{d}/OUT.png', '--size', '64x48'], ['--time'], False),
        ('render--size=8192x8192', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '8192x8192'], ['--size'], False),
        ('render--size=99999999999x1', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '99999999999x1'], ['--size'], True),
        ('render--size=0x0', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '0x0'], ['--size'], True),
        ('render--camera=1e39', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '64x48', '--camera', '1e39,0,0/0,0,0'], ['--camera'], True),
        ('render--camera=eye=target', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '64x48', '--camera', '1,1,1/1,1,1'], ['--camera'], True),
        ('render--camera=nan', skin, 'in.gltf', ['render', '{in}', '--out', '{d}/OUT.png', '--size', '64x48', '--camera', 'nan,0,0/0,0,0'], ['--camera'], True),
        ('cage--threads=100000', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage', '{d}/cage2.obj', '--out', '{d}/OUT.obj', '--threads', '100000'], ['--threads'], False),
        ('cage--threads=2^31-1', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage', '{d}/cage2.obj', '--out', '{d}/OUT.obj', '--threads', '2147483647', '--method', 'green'], ['--threads'], False),
        ('cage--sparsify=nan', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage', '{d}/cage2.obj', '--out', '{d}/OUT.obj', '--sparsify', 'nan'], ['--sparsify'], True),
        ('cage--sparsify=1e39', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--deformed-cage', '{d}/cage2.obj', '--out', '{d}/OUT.obj', '--sparsify', '1e39'], ['--sparsify'], True),
        ('cage--key=1e39', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--key', '1e39={d}/cage2.obj', '--out', '{d}/RIG.glb'], ['--key'], True),
        ('cage--key=nan', None, 'mesh.obj', ['cage', '{d}/mesh.obj', '--cage', '{d}/cage.obj', '--key', 'nan={d}/cage2.obj', '--out', '{d}/RIG.glb'], ['--key'], True),
        ('solve--threads=100000', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--threads', '100000', '--json'], ['--threads'], False),
        ('solve--skeleton-units=1e-300', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--threads', '1', '--skeleton-units', '1e-300', '--json'], ['--skeleton-units'], False),
        ('solve--skeleton-units=1e300', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--threads', '1', '--skeleton-units', '1e300', '--json'], ['--skeleton-units'], False),
        ('solve--skeleton-units=nan', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--threads', '1', '--skeleton-units', 'nan', '--json'], ['--skeleton-units'], False),
        ('solve--calibrate=0:2^31-1', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--threads', '1', '--calibrate', '0:2147483647', '--json'], ['--calibrate'], False),
        ('solve--calibrate=0:2^40', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--ball-joints', '--threads', '1', '--calibrate', '0:1099511627776', '--json'], ['--calibrate'], False),
        ('solve--robust-scale=1e300', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--threads', '1', '--robust-scale', '1e300', '--json'], ['--robust-scale'], True),
        ('solve--placement-prior=nan', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--threads', '1', '--placement-prior', 'nan', '--calibrate', '0:10', '--json'], ['--placement-prior'], True),
        ('solve--scale-prior=1e-300', 'arm', 'arm26.trc', ['solve', '{d}/arm26.trc', '--skeleton', '{d}/arm26.osim', '--threads', '1', '--bone-scales', '--scale-prior', '1e-300', '--json'], ['--scale-prior'], True),
    ]:
        if files is None:
            fs = {'mesh.obj': mesh_obj, 'cage.obj': cage_obj, 'cage2.obj': cage2_obj}
        elif files == 'arm':
            fs = {'arm26.trc': arm_trc_bytes, 'arm26.osim': arm_osim}
        elif files == 'amc':
            fs = {'in_01.amc': amc01, 'in.asf': asf01}
        else:
            fs = dict(files)
        outs = [re.sub(r'^\{d\}/', '', a.split('=')[-1]) for a in argv if '{d}/OUT' in a or '{d}/RIG' in a]
        seedname = {'in.bvh': 'sinusoidal.bvh', 'mesh.obj': 'cube', 'arm26.trc': 'arm26', 'in.glb': 'RiggedFigure.glb',
                    'in_01.amc': '01_01_f20.amc'}.get(main, 'gltf')
        add(Variant('options', seedname, label, lambda fs=fs: fs, main),
            [verb(argv[0], argv, outs, json_out='--json' in argv, allow_usage=usage, names=names)])
    # ik on the rest pose of seeds must work
    add(Variant('seed', 'sinusoidal.bvh', 'ik', lambda: bvh_in, 'in.bvh', 'seed'),
        [verb('ik', ['ik', '{in}', '--target', 'child3=1,2,0', '--json'], json_out=True)])
    add(Variant('seed', 'RiggedFigure.glb', 'ik', lambda: rig, 'in.glb', 'seed'),
        [verb('ik', ['ik', '{in}', '--target', 'arm_joint_L_3=0.3,1,0.2', '--json'], json_out=True)])


# --------------------------------------------------------------------------------------------
# Fuzz corpus (--emit-corpus)
# --------------------------------------------------------------------------------------------

# fuzz target name -> extensions of the main input files its reader takes
CORPUS_READERS = {'gltf': ('.gltf', '.glb'), 'bvh': ('.bvh',), 'c3d': ('.c3d',), 'trc': ('.trc',), 'osim': ('.osim',),
                  'obj': ('.obj',), 'iktasks': ('.xml',), 'markerset': ('.json',), 'asf': ('.asf',), 'amc': ('.amc',),
                  'mot': ('.mot', '.sto')}
CORPUS_MAX_LEN = 400000  # libFuzzer's -max_len in fuzz/CMakeLists.txt


def emit_corpus(reader, outdir):
    """Writes the main input of every variant whose main file READER reads into outdir, one
    file per distinct content (in case order; names from the case names, so deterministic).
    Symlinks, FIFOs, directories, side files and inputs over CORPUS_MAX_LEN are left out."""
    exts = CORPUS_READERS[reader]
    os.makedirs(outdir, exist_ok=True)
    seen_v, seen_b, names = set(), set(), set()
    written = too_big = not_bytes = dup = 0
    for c in CASES:
        v = c.variant
        if id(v) in seen_v or os.path.splitext(v.main)[1].lower() not in exts:
            continue
        seen_v.add(id(v))
        content = v._make().get(v.main)  # not files(): no caching of every variant at once
        if not isinstance(content, bytes):
            not_bytes += 1
            continue
        if len(content) > CORPUS_MAX_LEN:
            too_big += 1
            continue
        if content in seen_b:
            dup += 1
            continue
        seen_b.add(content)
        stem = re.sub(r'[^A-Za-z0-9._=+-]+', '_', 'hostile_%s_%s%s' % (v.cls, v.seed, '_' + v.label if v.label else ''))[:120]
        name, k = stem, 2
        while name in names:
            name, k = '%s_%d' % (stem, k), k + 1
        names.add(name)
        with open(os.path.join(outdir, name + os.path.splitext(v.main)[1]), 'wb') as f:
            f.write(content)
        written += 1
    print('hostile corpus %s: %d files in %s (left out: %d over %d bytes, %d duplicates, %d not regular files)'
          % (reader, written, outdir, too_big, CORPUS_MAX_LEN, dup, not_bytes))
    return 0


# --------------------------------------------------------------------------------------------
# Running and checking
# --------------------------------------------------------------------------------------------

def materialize(d, files):
    for rel, content in files.items():
        p = os.path.join(d, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        if isinstance(content, Symlink):
            os.symlink(content.target, p)
        elif isinstance(content, Fifo):
            os.mkfifo(p)
        else:
            with open(p, 'wb') as f:
                f.write(content)


def listing(d):
    out = set()
    for root, dirs, files in os.walk(d, followlinks=False):
        for n in dirs + files:
            out.add(os.path.relpath(os.path.join(root, n), d))
    return out


class StrictNumberError(ValueError):
    pass


def strict_loads(text):
    def bad_const(c):
        raise StrictNumberError('non-standard number literal %s' % c)

    def parse_float(s):
        v = float(s)
        if not math.isfinite(v):
            raise StrictNumberError('number literal %s overflows a double' % s)
        return v
    dec = json.JSONDecoder(parse_constant=bad_const, parse_float=parse_float)
    docs, i, n = [], 0, len(text)
    while True:
        while i < n and text[i] in ' \t\r\n':
            i += 1
        if i >= n:
            break
        obj, i = dec.raw_decode(text, i)
        docs.append(obj)
    return docs


def numeric_violation(obj, path='$'):
    """First place where a NUMERIC_KEYS value holds something other than numbers."""
    def allnum(v, p):
        if isinstance(v, bool) or v is None or isinstance(v, str):
            return p
        if isinstance(v, (int, float)):
            return None
        if isinstance(v, list):
            for k, x in enumerate(v):
                r = allnum(x, '%s[%d]' % (p, k))
                if r:
                    return r
            return None
        return None  # objects under such keys are structures (e.g. "weights": {...}); not judged
    stack = [(obj, path)]
    while stack:
        o, p = stack.pop()
        if isinstance(o, dict):
            for k, v in o.items():
                q = '%s.%s' % (p, k)
                if k in NUMERIC_KEYS and not isinstance(v, dict):
                    r = allnum(v, q)
                    if r:
                        return r
                stack.append((v, q))
        elif isinstance(o, list):
            for k, v in enumerate(o):
                stack.append((v, '%s[%d]' % (p, k)))
    return None


def check_json_text(text, what):
    try:
        docs = strict_loads(text)
    except StrictNumberError as e:
        return '%s: %s' % (what, e)
    except ValueError as e:
        return '%s: does not parse as JSON (%s)' % (what, str(e)[:120])
    for doc in docs:
        v = numeric_violation(doc)
        if v:
            return '%s: non-number (null/string) where a number belongs at %s' % (what, v)
    return None


BAD_NUM = re.compile(rb'(?i)(?<![a-z_])(-?nan|[-+]?inf(inity)?)(?![a-z_])')


def check_output_file(path, name):
    try:
        b = open(path, 'rb').read()
    except OSError as e:
        return 'output %s unreadable: %s' % (name, e)
    ext = os.path.splitext(name)[1].lower()
    if ext == '.glb':
        if len(b) < 20 or b[:4] != b'glTF' or u32(b, 4) != 2 or u32(b, 8) != len(b):
            return 'output %s is not a well-formed GLB (header)' % name
        jl = u32(b, 12)
        if 20 + jl > len(b) or u32(b, 16) != 0x4E4F534A:
            return 'output %s has a bad JSON chunk header' % name
        try:
            jt = b[20:20 + jl].decode('utf-8')
        except UnicodeDecodeError:
            return 'output %s: JSON chunk is not UTF-8' % name
        r = check_json_text(jt, 'output %s JSON chunk' % name)
        if r:
            return r
        try:
            doc = json.loads(jt)
            at = 20 + jl
            binc = b[at + 8:at + 8 + u32(b, at)] if at + 8 <= len(b) else b''
            bad = float_accessors_nonfinite(doc, binc)
            if bad:
                return 'output %s: %s' % (name, bad)
        except Exception:
            pass
        return None
    if ext in ('.gltf', '.json'):
        try:
            t = b.decode('utf-8')
        except UnicodeDecodeError:
            return 'output %s is not UTF-8' % name
        return check_json_text(t, 'output %s' % name)
    if ext in ('.bvh', '.obj', '.trc'):
        if ext == '.bvh':
            b = b[b.find(b'MOTION'):] if b'MOTION' in b else b
        elif ext == '.obj':
            b = b'\n'.join(l for l in b.split(b'\n') if l.startswith((b'v ', b'vn ', b'vt ')))
        else:
            b = b'\n'.join(b.split(b'\n')[5:])
        m = BAD_NUM.search(b)
        if m:
            return 'output %s contains the number %r' % (name, m.group(0).decode('latin-1'))
        return None
    if ext == '.png':
        if b[:8] != b'\x89PNG\r\n\x1a\n':
            return 'output %s is not a PNG' % name
    return None


def float_accessors_nonfinite(doc, binc):
    views = doc.get('bufferViews', [])
    for ai, a in enumerate(doc.get('accessors', [])):
        if a.get('componentType') != 5126 or 'bufferView' not in a:
            continue
        bv = views[a['bufferView']]
        if bv.get('buffer', 0) != 0:
            continue
        nc = COMP.get(a.get('type'), 1)
        stride = bv.get('byteStride') or 4 * nc
        base = bv.get('byteOffset', 0) + a.get('byteOffset', 0)
        cnt = min(a.get('count', 0), 200000)
        for i in range(cnt):
            o = base + i * stride
            if o + 4 * nc > len(binc):
                return 'accessors[%d] reaches past the BIN chunk' % ai
            for v in struct.unpack_from('<%df' % nc, binc, o):
                if not math.isfinite(v):
                    return 'accessors[%d] element %d holds %r' % (ai, i, v)
    return None


def strip_warnings(err):
    lines = err.split('\n')
    k = 0
    while k < len(lines) and (lines[k].startswith('warning:') or lines[k].startswith('animkit: warning:')):
        k += 1
    return '\n'.join(lines[k:])


def limits_fn(mem_bytes):
    def fn():
        resource.setrlimit(resource.RLIMIT_AS, (mem_bytes, mem_bytes))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
    return fn


def run_case(case, args):
    d = tempfile.mkdtemp(prefix='hostile-', dir=args.tmp)
    try:
        files = case.variant.files()
        materialize(d, files)
        before = listing(d)
        main = os.path.join(d, case.variant.main)
        argv = [args.cli] + [a.replace('{in}', main).replace('{d}', d) for a in case.argv]
        deadline = time.monotonic() + 180
        while True:  # the CLI may be relinked under us: wait for it to be executable again
            try:
                p = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=d,
                                     preexec_fn=limits_fn(args.mem_mib << 20), start_new_session=True)
                break
            except OSError as e:
                if e.errno not in (errno.EACCES, errno.ENOENT, errno.ETXTBSY, errno.ENOEXEC) or time.monotonic() > deadline:
                    raise
                time.sleep(2)
        t0 = time.monotonic()
        timed_out = False
        try:
            out, err = p.communicate(timeout=args.timeout)
        except subprocess.TimeoutExpired:
            timed_out = True
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            out, err = p.communicate()
        secs = time.monotonic() - t0
        after = listing(d)
        reasons, skipped = check(case, p.returncode, timed_out, out, err, before, after, d, main, args)
        if reasons and args.keep_failed:
            keep = os.path.join(args.keep_failed, re.sub(r'[^A-Za-z0-9._=+-]+', '_', case.name))
            shutil.rmtree(keep, ignore_errors=True)
            os.makedirs(keep, exist_ok=True)
            materialize(keep, files)
            argv = [a.replace(d, keep) for a in argv]
        if args.show:
            print('---- %s: rc %s%s, %.2fs\n    %s' % (case.name, p.returncode, ' (timeout)' if timed_out else '', secs,
                                                     err.decode('utf-8', 'replace')[-300:].strip().replace('\n', '\n    ')), flush=True)
        return case, reasons, skipped, err, secs, argv
    finally:
        case.variant.release()
        shutil.rmtree(d, ignore_errors=True)


def check(case, rc, timed_out, out, err_b, before, after, d, main, args):
    reasons = []
    err = err_b.decode('utf-8', 'replace')
    created = sorted(after - before)
    tmp_left = [c for c in created if '.tmp' in os.path.basename(c)]
    if timed_out:
        reasons.append('timeout after %gs (killed)' % args.timeout)
    elif rc < 0:
        try:
            sig = signal.Signals(-rc).name
        except ValueError:
            sig = str(-rc)
        reasons.append('killed by signal %s' % sig)
    if case.kind == 'external' and rc == 2 and 'allow-external-uris' in err:
        return [], True
    if not timed_out and rc >= 0:
        if rc == 2 and not case.allow_usage:
            reasons.append('exit 2 (usage) for a well-formed command line')
        elif rc not in (0, 1, 2):
            reasons.append('exit code %d' % rc)
    if case.expect_ok and rc != 0:
        reasons.append('expected exit 0 (%s)' % ('seed must pass' if case.kind == 'seed' else 'external URI allowed'))
    if case.expect_err and rc != 1 and not timed_out and rc >= 0:
        reasons.append('expected exit 1 with %s, got exit %d' % (', '.join(repr(t) for t in case.expect_err), rc))
    if case.kind == 'escape' and rc == 0:
        reasons.append('exit 0: the buffer/image outside the file\'s folder was accepted')
    if tmp_left:
        reasons.append('left temporary file(s): %s' % ', '.join(tmp_left))
    mem_hint = 'std::bad_alloc' in err or 'Cannot allocate memory' in err
    if rc == 1:
        body = strip_warnings(err)
        if not body.startswith('animkit: error:'):
            reasons.append('stderr does not start with "animkit: error:"')
        names = [os.path.basename(main), main] + case.names
        if not any(n and n in body for n in names):
            reasons.append('error does not name %s' % (os.path.basename(main) if not case.names else
                                                         ' or '.join([os.path.basename(main)] + case.names)))
        missing = [t for t in case.expect_err if t not in body]
        if missing:
            reasons.append('the message lacks %s' % ', '.join(repr(t) for t in missing))
        leaked = [t for t in FORBIDDEN if t in err]
        if leaked:
            reasons.append('leaks raw C++ text %s' % ', '.join(repr(t) for t in leaked))
        if created:
            reasons.append('exit 1 but created: %s' % ', '.join(created))
    elif rc != 0 and created and not timed_out:
        reasons.append('failed (rc %d) and created: %s' % (rc, ', '.join(created)))
    if rc == 0 and not timed_out:
        try:
            text = out.decode('utf-8')
        except UnicodeDecodeError as e:
            text = None
            reasons.append('stdout is not valid UTF-8 (%s)' % e)
        if text is not None and case.json_out:
            if not text.strip():
                reasons.append('--json printed nothing')
            else:
                r = check_json_text(text, 'stdout')
                if r:
                    reasons.append(r)
        for o in case.outputs:
            p = os.path.join(d, o)
            if os.path.exists(p):
                r = check_output_file(p, o)
                if r:
                    reasons.append(r)
            elif case.kind == 'seed':
                reasons.append('output %s not written' % o)
    if mem_hint and reasons:
        reasons.append('(out of memory under RLIMIT_AS %d MiB)' % args.mem_mib)
    return reasons, False


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--cli', default=os.path.join(REPO, 'build', 'animkit'))
    ap.add_argument('--data', default=os.path.join(os.path.dirname(REPO), 'shared', 'data'))
    ap.add_argument('--only', action='append', default=[], help='run only cases whose name contains this (repeatable: any)')
    ap.add_argument('--list', action='store_true', help='list the case names and exit')
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--timeout', type=float, default=15.0, help='seconds per run')
    ap.add_argument('--mem-mib', type=int, default=1024, help='RLIMIT_AS of each run')
    ap.add_argument('--tmp', default=None, help='where the per-case temporary directories go')
    ap.add_argument('--keep-failed', default=None, help='copy the inputs of failing cases into this directory')
    ap.add_argument('--verbose', action='store_true', help='also print passing cases with their time')
    ap.add_argument('--show', action='store_true', help='print every run\'s exit code and the end of its stderr')
    ap.add_argument('--emit-corpus', nargs=2, metavar=('READER', 'OUTDIR'), default=None,
                    help='write the main input of every case for READER (%s) into OUTDIR as a fuzz seed corpus and exit '
                         '(no CLI runs)' % ', '.join(CORPUS_READERS))
    args = ap.parse_args()

    if args.emit_corpus and args.emit_corpus[0] not in CORPUS_READERS:
        ap.error('--emit-corpus: unknown reader %r (one of %s)' % (args.emit_corpus[0], ', '.join(CORPUS_READERS)))
    build_cases(args.data)
    if args.emit_corpus:
        return emit_corpus(*args.emit_corpus)
    cases = [c for c in CASES if not args.only or any(o in c.name for o in args.only)]
    if args.list:
        for c in cases:
            print(c.name)
        print('%d cases' % len(cases))
        return 0
    if not os.access(args.cli, os.X_OK):
        print('animkit CLI not found or not executable: %s' % args.cli, file=sys.stderr)
        return 2
    args.cli = os.path.abspath(args.cli)
    for c in CASES:
        if c not in cases:
            c.variant.uses -= 1
    passed = failed = skipped = 0
    t0 = time.monotonic()
    slow = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        futs = [ex.submit(run_case, c, args) for c in cases]
        for fu in futs:
            try:
                case, reasons, skip, err, secs, argv = fu.result()
            except Exception as e:  # a harness problem: report it as a failure of that case
                failed += 1
                print('FAIL harness: %r' % e, flush=True)
                continue
            slow.append((secs, case.name))
            if skip:
                skipped += 1
                continue
            if reasons:
                failed += 1
                e = err.decode('utf-8', 'replace')[:300].replace('\n', '\n    ')
                print('FAIL %s: %s' % (case.name, '; '.join(reasons)), flush=True)
                print('    $ animkit %s' % ' '.join("'%s'" % a if re.search(r'[^\w@%+=:,./-]', a) else a for a in argv[1:]), flush=True)
                if e.strip():
                    print('    ' + e, flush=True)
            else:
                passed += 1
                if args.verbose:
                    print('ok   %s (%.2fs)' % (case.name, secs), flush=True)
    if args.verbose:
        slow.sort(reverse=True)
        for s, n in slow[:15]:
            print('slowest: %.2fs %s' % (s, n))
        print('wall time %.1fs' % (time.monotonic() - t0))
    if skipped:
        print('note: %d case(s) skipped: the CLI does not know --allow-external-uris' % skipped)
    print('%d passed, %d failed' % (passed, failed))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
