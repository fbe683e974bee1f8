#!/usr/bin/python3
"""Plots a session from its CSV export (tentacle-export FILE --csv DIR) as one PNG of four panels
against time: the EMG envelope per channel, the activation with its threshold, the coiling motor's
current with the contact events marked, and the haptic zones (with the coiling rotation). Time is
the samples' header.source_time_ns, in s from the first sample of the export. Headless (Agg), only
Debian's python3-pandas, python3-matplotlib and python3-numpy (deploy/install-deps.sh).

    deploy/plot-recording.py DIR [-o DIR/recording.png] [--coil-motor 1] [--title TEXT]

Exit codes: 0 done, 1 the export holds none of the four topics or a file is unreadable, 2 bad
command line (argparse)."""

import argparse
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd
except ImportError as error:  # say which package, not a traceback
    sys.exit(f"plot-recording: {error}; install python3-pandas, python3-matplotlib and "
             "python3-numpy (bash deploy/install-deps.sh)")

TIME = "header.source_time_ns"
FILES = {
    "envelope": "tentacle_emg_envelope.csv",
    "activation": "tentacle_control_activation.csv",
    "motor": "tentacle_actuation_motor_state.csv",
    "contact": "tentacle_detection_contact.csv",
    "state": "tentacle_kinematics_state.csv",
    "tactors": "tentacle_haptics_tactor_command.csv",
}


def load(directory, key, wanted):
    """The export's CSV of `key`, only the columns `wanted` (a predicate) keeps, or None."""
    path = os.path.join(directory, FILES[key])
    if not os.path.exists(path):
        return None
    try:
        frame = pd.read_csv(path, usecols=lambda c: c == TIME or wanted(c))
    except (ValueError, pd.errors.ParserError) as error:
        sys.exit(f"plot-recording: {path}: {error}")
    if TIME not in frame.columns:
        sys.exit(f"plot-recording: {path}: no {TIME} column (not a tentacle-export CSV)")
    return frame


def channels(frame, prefix):
    """Columns prefix[0], prefix[1], ... up to the largest channel_count seen (all if none)."""
    names = [c for c in frame.columns if c.startswith(prefix + "[")]
    names.sort(key=lambda c: int(c[len(prefix) + 1:-1]))
    if "channel_count" in frame.columns and len(frame):
        names = names[: max(1, int(frame["channel_count"].max()))]
    return names


def is_detection(kind):
    return str(kind) in ("CONTACT_DETECTED", "0")


def no_data(axis, what):
    axis.text(0.5, 0.5, f"no {what} in this export", transform=axis.transAxes,
              ha="center", va="center", color="0.5")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("directory", help="the export directory (tentacle-export --csv DIR)")
    parser.add_argument("-o", "--output", help="the PNG to write (default DIR/recording.png)")
    parser.add_argument("--coil-motor", type=int, default=1,
                        help="Dynamixel id of the coiling motor (coil_motor_id, default 1)")
    parser.add_argument("--title", help="title above the panels (default: the directory)")
    args = parser.parse_args()
    if not os.path.isdir(args.directory):
        parser.error(f"{args.directory} is not a directory")
    output = args.output or os.path.join(args.directory, "recording.png")

    d = args.directory
    envelope = load(d, "envelope", lambda c: c.startswith("envelope[") or c == "channel_count")
    activation = load(d, "activation", lambda c: c.startswith("activation[") or
                      c in ("channel_count", "threshold"))
    motor = load(d, "motor", lambda c: c in ("motor_id", "current_ma", "rotation_deg"))
    contact = load(d, "contact", lambda c: c in ("kind", "motor_id", "detection_time_ns"))
    state = load(d, "state", lambda c: c in ("zone", "zone_count", "motor_rotation_deg"))
    if state is None:
        state = load(d, "tactors", lambda c: c == "zone")
    frames = [f for f in (envelope, activation, motor, contact, state) if f is not None]
    if not any(len(f) for f in frames):
        sys.exit(f"plot-recording: {d} holds none of " + ", ".join(FILES.values()) +
                 " with rows (export a recording with tentacle-export FILE --csv DIR)")
    t0 = min(int(f[TIME].min()) for f in frames if len(f))

    def seconds(ns):
        return (np.asarray(ns, dtype=np.int64) - t0) / 1e9

    fig, axes = plt.subplots(4, 1, figsize=(12, 11), sharex=True,
                             gridspec_kw={"height_ratios": [1.2, 1, 1, 0.8]})
    fig.suptitle(args.title or os.path.basename(os.path.abspath(d)), fontsize=13)

    def per_channel(ax, frame, prefix, what):
        """Plots prefix[i] of every channel; False (and a note) when there is no data."""
        if frame is None or not len(frame):
            no_data(ax, what)
            return False
        t = seconds(frame[TIME])
        for i, column in enumerate(channels(frame, prefix)):
            ax.plot(t, frame[column], lw=1.0, label=f"channel {i}")
        return True

    ax = axes[0]
    if per_channel(ax, envelope, "envelope", "EMG envelope"):
        ax.legend(loc="upper right", fontsize=8, ncol=4)
    ax.set_ylabel("EMG envelope\n(ADC counts)")
    ax.set_title("EMG envelope per channel", loc="left", fontsize=10)

    ax = axes[1]
    if per_channel(ax, activation, "activation", "activation"):
        if "threshold" in activation.columns:
            ax.step(seconds(activation[TIME]), activation["threshold"], where="post", color="k",
                    ls="--", lw=1.2, label="threshold")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(loc="upper right", fontsize=8, ncol=5)
    ax.set_ylabel("activation\n[0, 1]")
    ax.set_title("Activation and the intention threshold", loc="left", fontsize=10)

    ax = axes[2]
    coil = None
    if motor is not None and len(motor):
        coil = motor[motor["motor_id"] == args.coil_motor]
    if coil is not None and len(coil):
        ax.plot(seconds(coil[TIME]), coil["current_ma"], color="tab:blue", lw=1.0,
                label=f"motor {args.coil_motor} current")
    else:
        no_data(ax, f"state of motor {args.coil_motor}")
    if contact is not None and len(contact):
        first = {True: True, False: True}
        for _, event in contact.iterrows():
            detected = is_detection(event["kind"])
            ax.axvline(seconds([event["detection_time_ns"]])[0],
                       color="tab:red" if detected else "0.4", ls="-" if detected else ":",
                       lw=1.6, label=("contact" if detected else "release")
                       if first[detected] else None)
            first[detected] = False
    ax.legend(loc="upper left", fontsize=8)
    ax.set_ylabel("current (mA)")
    ax.set_title("Coiling motor current and contact events", loc="left", fontsize=10)

    ax = axes[3]
    if state is not None and len(state):
        t = seconds(state[TIME])
        ax.step(t, state["zone"], where="post", color="tab:green", lw=1.6, label="zone")
        top = int(state["zone_count"].max()) if "zone_count" in state.columns else \
            int(state["zone"].max())
        ax.set_yticks(range(0, max(top, 1) + 1))
        ax.set_ylim(-0.3, max(top, 1) + 0.3)
        if "motor_rotation_deg" in state.columns:
            twin = ax.twinx()
            twin.plot(t, state["motor_rotation_deg"], color="0.6", lw=0.8)
            twin.set_ylabel("rotation (deg)", color="0.45")
        ax.legend(loc="upper left", fontsize=8)
    else:
        no_data(ax, "zones")
    ax.set_ylabel("zone")
    ax.set_xlabel("time (s) since the first sample")
    ax.set_title("Haptic zone (and the coiling rotation)", loc="left", fontsize=10)

    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    try:
        fig.savefig(output, dpi=110)
    except OSError as error:
        sys.exit(f"plot-recording: cannot write {output}: {error}")
    print(output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
