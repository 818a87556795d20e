#!/usr/bin/env python3
"""Writes small seed inputs for the fuzz targets into fuzz/seeds/<target>/ (standard library only).

usage: python3 fuzz/make_seeds.py

wav: 50 ms tones in every encoding the reader supports (PCM 8/16/24/32-bit, float 32, mono and
stereo, 8/16/22.05/44.1/48 kHz). stroke: a few strokes (arc, line, circle, one point) as f32
triples. text_formats: the project's own rig file and a Rhubarb TSV/JSON/XML example.
gltf_and_capture: a tiny glTF with a morph target and a weights animation, a Live Link Face CSV,
a TRC marker file.
"""
import math
import os
import struct

ROOT = os.path.dirname(os.path.abspath(__file__))


def wav_bytes(rate, channels, bits, fmt_float, seconds=0.05):
    frames = int(rate * seconds)
    data = bytearray()
    for i in range(frames):
        v = 0.5 * math.sin(2 * math.pi * 220 * i / rate) * (1 + 0.5 * math.sin(2 * math.pi * 3 * i / rate))
        for _ in range(channels):
            if fmt_float:
                data += struct.pack('<f', v)
            elif bits == 8:
                data += struct.pack('<B', int(128 + 127 * v))
            elif bits == 16:
                data += struct.pack('<h', int(32767 * v))
            elif bits == 24:
                data += int(8388607 * v).to_bytes(3, 'little', signed=True)
            else:
                data += struct.pack('<i', int(2147483647 * v))
    block = channels * bits // 8
    fmt = struct.pack('<HHIIHH', 3 if fmt_float else 1, channels, rate, rate * block, block, bits)
    body = b'WAVE' + b'fmt ' + struct.pack('<I', len(fmt)) + fmt + b'data' + struct.pack('<I', len(data)) + bytes(data)
    return b'RIFF' + struct.pack('<I', len(body)) + body


def stroke_bytes(region, points):
    out = bytes([region])
    for x, y, t in points:
        out += struct.pack('<fff', x, y, t)
    return out


def write(target, name, data):
    folder = os.path.join(ROOT, 'seeds', target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, name), 'wb') as f:
        f.write(data)


def main():
    for rate, channels, bits, fl in [(16000, 1, 16, False), (8000, 1, 8, False), (22050, 2, 24, False),
                                     (44100, 1, 32, False), (48000, 2, 32, True)]:
        write('wav', f'tone_{rate}_{channels}ch_{bits}{"f" if fl else ""}.wav', wav_bytes(rate, channels, bits, fl))
    n = 32
    arc = [(100 + 200 * s, 300 - 60 * math.sin(math.pi * s), 0.01 * i) for i, s in ((i, i / (n - 1)) for i in range(n))]
    line = [(100 + 5 * i, 200 + 2 * i, 0.01 * i) for i in range(n)]
    circle = [(200 + 50 * math.cos(2 * math.pi * i / (n - 1)), 200 + 50 * math.sin(2 * math.pi * i / (n - 1)), 0.01 * i)
              for i in range(n)]
    write('stroke', 'arc_mouth', stroke_bytes(2, arc))
    write('stroke', 'line_left_eye', stroke_bytes(0, line))
    write('stroke', 'circle_right_eye', stroke_bytes(1, circle))
    write('stroke', 'one_point', stroke_bytes(0, line[:1]))
    with open(os.path.join(ROOT, '..', 'assets', 'rigs', 'morph_stress_test.facerig.ron'), 'rb') as f:
        write('text_formats', 'rig.facerig.ron', f.read())
    write('text_formats', 'cues.tsv', b'0.00\tX\n0.25\tB\n0.40\tD\n0.62\tA\n0.80\tX\n')
    write('text_formats', 'cues.json', b'{"metadata": {"soundFile": "a.wav", "duration": 0.8}, "mouthCues": '
          b'[{"start": 0.0, "end": 0.25, "value": "X"}, {"start": 0.25, "end": 0.8, "value": "D"}]}')
    write('text_formats', 'cues.xml', b'<rhubarbResult><metadata><soundFile>a.wav</soundFile><duration>0.8</duration>'
          b'</metadata><mouthCues><mouthCue start="0.00" end="0.25">X</mouthCue>'
          b'<mouthCue start="0.25" end="0.80">D</mouthCue></mouthCues></rhubarbResult>')
    # gltf_and_capture: a glTF with one morph target and a weights animation (buffers as data URIs),
    # a Live Link Face CSV and a TRC marker file.
    import base64
    import json
    positions = struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0)
    deltas = struct.pack('<9f', 0, 0, 0.1, 0, 0, 0.1, 0, 0, 0.1)
    times = struct.pack('<2f', 0.0, 1.0)
    weights = struct.pack('<2f', 0.0, 1.0)
    blob = positions + deltas + times + weights
    gltf = {
        'asset': {'version': '2.0'},
        'buffers': [{'byteLength': len(blob), 'uri': 'data:application/octet-stream;base64,' + base64.b64encode(blob).decode()}],
        'bufferViews': [{'buffer': 0, 'byteOffset': o, 'byteLength': n} for o, n in [(0, 36), (36, 36), (72, 8), (80, 8)]],
        'accessors': [
            {'bufferView': 0, 'componentType': 5126, 'count': 3, 'type': 'VEC3', 'min': [0, 0, 0], 'max': [1, 1, 0]},
            {'bufferView': 1, 'componentType': 5126, 'count': 3, 'type': 'VEC3', 'min': [0, 0, 0.1], 'max': [0, 0, 0.1]},
            {'bufferView': 2, 'componentType': 5126, 'count': 2, 'type': 'SCALAR', 'min': [0], 'max': [1]},
            {'bufferView': 3, 'componentType': 5126, 'count': 2, 'type': 'SCALAR'},
        ],
        'meshes': [{'primitives': [{'attributes': {'POSITION': 0}, 'targets': [{'POSITION': 1}]}],
                    'weights': [0.0], 'extras': {'targetNames': ['jawOpen']}}],
        'nodes': [{'mesh': 0}],
        'scenes': [{'nodes': [0]}],
        'animations': [{'channels': [{'sampler': 0, 'target': {'node': 0, 'path': 'weights'}}],
                        'samplers': [{'input': 2, 'output': 3}]}],
    }
    write('gltf_and_capture', 'morph.gltf', json.dumps(gltf).encode())
    write('gltf_and_capture', 'take.csv', b'Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen,MouthSmileLeft\n'
          b'00:00:00:00.000,3,0.0,0.1,0.2\n00:00:00:01.000,3,0.5,0.3,0.2\n00:00:00:02.000,3,0.9,0.0,0.1\n')
    write('gltf_and_capture', 'markers.trc', b'PathFileType\t4\t(X/Y/Z)\tm.trc\n'
          b'DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n'
          b'30\t30\t2\t2\tmm\t30\t1\t2\nFrame#\tTime\tA\t\t\tB\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n'
          b'1\t0.0\t1\t2\t3\t4\t5\t6\n2\t0.0333\t1.5\t2\t3\t4\t5.5\t6\n')


if __name__ == '__main__':
    main()
