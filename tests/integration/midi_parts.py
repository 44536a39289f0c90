"""MIDI parts written by mido (PyPI), and what `timpanistd import`, `check -v`
and `render --events` must make of them. Used by tests/integration/midi*.sh.

  midi_parts.py write DIR            writes the parts into DIR
  midi_parts.py onsets FILE.mid      prints each note-on: seconds, key, velocity
                                     (mido's own reading of the file, tempo map
                                     and all), for the notes import takes
  midi_parts.py compare FILE.mid EVENTS.csv CHECK_V.txt
                                     "ok"/"not ok" lines: each note's primary
                                     impact within 2 ms RMS of its note-on (after
                                     the score's 1 s start), its pitch and its
                                     dynamic those of the note
"""
import csv
import math
import sys

import mido

START_S = 1.0  # the score's first note sounds at 1 s (TP_MIDI_START_S)
DRUM_CHANNEL = 9  # General MIDI's channel 10, 0-based


def track_of(notes, channel=0):
    """A track of (tick, key, velocity, length) notes, absolute ticks."""
    events = []
    for tick, key, velocity, length in notes:
        events.append((tick, 1, mido.Message("note_on", note=key, velocity=velocity,
                                             channel=channel)))
        events.append((tick + length, 0, mido.Message("note_off", note=key, velocity=0,
                                                      channel=channel)))
    return events


def save(path, tracks, ppqn=480, fmt=1):
    """tracks: lists of (tick, order, message) with absolute ticks."""
    mid = mido.MidiFile(type=fmt, ticks_per_beat=ppqn)
    for events in tracks:
        track = mido.MidiTrack()
        last = 0
        for tick, _, message in sorted(events, key=lambda e: (e[0], e[1])):
            track.append(message.copy(time=tick - last))
            last = tick
        mid.tracks.append(track)
    mid.save(path)


def tempo(tick, bpm):
    return (tick, -1, mido.MetaMessage("set_tempo", tempo=mido.bpm2tempo(bpm)))


def meter(tick, numerator, denominator):
    return (tick, -1, mido.MetaMessage("time_signature", numerator=numerator,
                                       denominator=denominator))


def write(directory):
    q = 480
    # one pitch (C3, on the 26-inch drum alone), velocities pp..ff, eighths
    # and quarters, the tempo changing between two note-ons and on one
    velocities = [30, 45, 60, 75, 90, 110, 127, 20, 64, 80, 96, 112]
    ticks = [0, q // 2, q, 3 * q // 2, 2 * q, 3 * q, 4 * q, 9 * q // 2, 5 * q, 6 * q, 13 * q // 2,
             7 * q]
    notes = [(t, 48, v, q // 4) for t, v in zip(ticks, velocities)]
    conductor = [tempo(0, 100), meter(0, 3, 4), tempo(q * 5 // 4, 80), tempo(5 * q, 132)]
    save(f"{directory}/one-drum-f0.mid", [conductor + track_of(notes)], fmt=0)
    # format 1: the conductor track, the part on channel 2, and drums on
    # channel 10 at the same times (left out by default)
    drums = track_of([(t, 38, 100, 60) for t in ticks], channel=DRUM_CHANNEL)
    save(f"{directory}/one-drum-f1.mid",
         [[tempo(0, 90), meter(0, 4, 4), tempo(2 * q, 72)], track_of(notes, channel=1), drums])
    # the standard four with retunings (D2 F2 A2 D3, then G2 and C3)
    keys = [38, 45, 41, 50, 38, 45, 43, 50, 38, 48, 43, 50]
    save(f"{directory}/four-drums.mid",
         [[tempo(0, 96)], track_of([(i * q, k, 80, q // 2) for i, k in enumerate(keys)])])
    # a tremolo: sixteenths of one pitch at 120 bpm
    save(f"{directory}/tremolo.mid",
         [[tempo(0, 120)], track_of([(i * q // 4, 48, 80, q // 8) for i in range(8)])])
    # quintuplets at 120 (10 a second: the 26-inch drum's own roll rate at C3),
    # and triplet sixteenths (12 a second), then a quarter note
    save(f"{directory}/default-tremolo.mid",
         [[tempo(0, 120)], track_of([(i * q // 5, 48, 80, q // 8) for i in range(8)])])
    save(f"{directory}/fast-tremolo.mid",
         [[tempo(0, 120)], track_of([(i * q // 6, 48, 80, q // 8) for i in range(9)] +
                                    [(2 * q, 48, 100, q)])])
    # a chromatic run in sixteenths at 120: no set retunes that fast
    save(f"{directory}/chromatic.mid",
         [[tempo(0, 120)], track_of([(i * q // 4, 37 + i, 80, q // 8) for i in range(14)])])
    # B0, below every drum
    save(f"{directory}/too-low.mid", [[tempo(0, 120)], track_of([(0, 48, 80, q), (q, 23, 80, q)])])
    # two notes at once in bar 2
    save(f"{directory}/chord.mid",
         [[tempo(0, 120)], track_of([(0, 48, 80, q), (4 * q + q // 2, 48, 80, q),
                                     (4 * q + q // 2, 52, 80, q)])])
    # three notes at once
    save(f"{directory}/chord3.mid",
         [[tempo(0, 120)], track_of([(0, 48, 80, q), (q, 48, 80, q), (q, 52, 80, q),
                                     (q, 55, 80, q)])])


def note_ons(path, channel=None):
    """(seconds, key, velocity) of every note-on import takes by default."""
    out, now = [], 0.0
    for message in mido.MidiFile(path):
        now += message.time
        if message.type != "note_on" or message.velocity == 0:
            continue
        if (channel is None and message.channel != DRUM_CHANNEL) or message.channel == channel:
            out.append((now, message.note, message.velocity))
    return out


def dynamic_of(velocity):
    marks = [(33, "pp"), (49, "p"), (64, "mp"), (80, "mf"), (96, "f"), (112, "ff")]
    best = marks[0]
    for mark in marks[1:]:
        if abs(velocity - mark[0]) <= abs(velocity - best[0]):
            best = mark
    return best[1]


def report(name, good, detail=""):
    print(("ok " if good else "not ok ") + name + (f" ({detail})" if detail else ""))
    return good


def compare(mid, events_csv, check_v):
    """A note-on is a score entry, in order: a note, a stroke of a roll, or a
    hand of a double stop, the lower note's first (check -v's note, stroke
    and hand columns), and its primary impact is the events' primary of that
    note, stroke and hand."""
    ons = sorted(note_ons(mid), key=lambda on: (on[0], on[1]))
    first = ons[0][0]
    with open(events_csv) as f:
        primary = {(int(r["note"]), int(r["stroke"]), r["hand"]): float(r["time"])
                   for r in csv.DictReader(f) if r["primary"] == "1"}
    rows = []
    for line in open(check_v):
        words = line.split()
        if len(words) >= 11 and words[0].isdigit():  # note .. pitch_hz stroke
            rows.append(words)
    keys = [(int(w[0]), int(w[10]), w[2]) for w in rows]
    report(f"{mid}: a score entry per note-on", len(rows) == len(ons),
           f"{len(rows)} of {len(ons)}")
    struck = [i for i in range(min(len(rows), len(ons))) if keys[i] in primary]
    report(f"{mid}: a primary impact per note", len(struck) == len(ons),
           f"{len(struck)} of {len(ons)}")
    errors = [primary[keys[i]] - START_S - (ons[i][0] - first) for i in struck]
    rms = math.sqrt(sum(e * e for e in errors) / max(len(errors), 1))
    print(f"# {mid}: impact - note-on: rms {rms * 1e3:.3f} ms, "
          f"largest {max((abs(e) for e in errors), default=0) * 1e3:.3f} ms over "
          f"{len(errors)} notes")
    report(f"{mid}: impacts within 2 ms RMS of the note-ons", rms <= 0.002,
           f"{rms * 1e3:.3f} ms")
    pitches = [abs(float(rows[i][9]) - 440.0 * 2 ** ((ons[i][1] - 69) / 12)) <= 0.01
               for i in range(min(len(rows), len(ons)))]
    report(f"{mid}: each note at its MIDI pitch", len(pitches) == len(ons) and all(pitches))
    dynamics = [rows[i][5] == dynamic_of(ons[i][2]) for i in range(min(len(rows), len(ons)))]
    report(f"{mid}: each note at its velocity's dynamic",
           len(dynamics) == len(ons) and all(dynamics))


if __name__ == "__main__":
    if sys.argv[1] == "write":
        write(sys.argv[2])
    elif sys.argv[1] == "onsets":
        for t, k, v in note_ons(sys.argv[2]):
            print(f"{t:.6f} {k} {v}")
    elif sys.argv[1] == "compare":
        compare(*sys.argv[2:5])
