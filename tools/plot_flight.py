#!/usr/bin/env python3
"""Plot a SITL flight log as Figures 6-8 of "The dynamic model of a
high-rise firefighting drone", plus an overview figure.

Usage:
    tools/plot_flight.py DIR/flight.csv [--out OUTDIR]

OUTDIR defaults to the CSV's folder. Writes fig6_euler.png, fig7_angles.png,
fig8_trajectory.png and overview.png there and prints their paths.

The CSV has one header row (columns looked up by name, extra ones ignored)
and numeric rows. Required: t_s, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps,
roll_deg, pitch_deg, yaw_deg, w1..w4_radps, thrust_n, mass_kg. Optional:
u_mps, v_mps, w_mps (body velocities, paper frame: x forward, y left, z up)
and x_sp_m, y_sp_m, z_sp_m (setpoints). Exit code 2 on a missing file,
an empty file, a missing required column or a non-numeric value.

Install the plotting deps with: pip install -r tools/requirements-plot.txt
"""
import argparse
import csv
import sys
from pathlib import Path

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as e:
    sys.exit(f"plot_flight: error: {e}; run: pip install -r tools/requirements-plot.txt")

ROTORS = [f"w{i}_radps" for i in range(1, 5)]
REQUIRED = ["t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps",
            "roll_deg", "pitch_deg", "yaw_deg", *ROTORS, "thrust_n", "mass_kg"]
BODY_VEL = ["u_mps", "v_mps", "w_mps"]
SETPOINT = ["x_sp_m", "y_sp_m", "z_sp_m"]
MIN_SPEED = 0.1  # m/s; below this the flight/aerodynamic angles are undefined


def fail(msg):
    print(f"plot_flight: error: {msg}", file=sys.stderr)
    sys.exit(2)


def load(path):
    """Return {column: np.ndarray} for every column of the CSV."""
    if not path.is_file():
        fail(f"no such file: {path}")
    with path.open(newline="") as f:
        rows = [r for r in csv.reader(f) if r and any(c.strip() for c in r)]
    if len(rows) < 2:
        fail(f"{path} is empty (needs a header row and at least one data row)")
    header = [h.strip() for h in rows[0]]
    for col in REQUIRED:
        if col not in header:
            fail(f"{path}: missing required column '{col}'")
    for n, r in enumerate(rows[1:], 2):
        if len(r) != len(header):
            fail(f"{path}: row {n} has {len(r)} fields, header has {len(header)}")
    try:
        data = np.array([[float(c) for c in r] for r in rows[1:]])
    except ValueError as e:
        fail(f"{path}: non-numeric value ({e})")
    return {h: data[:, i] for i, h in enumerate(header)}


def has(d, cols):
    return all(c in d for c in cols)


def flight_angles(d):
    """Flight-path angle gamma and course chi (deg), z up."""
    vx, vy, vz = d["vx_mps"], d["vy_mps"], d["vz_mps"]
    ground = np.hypot(vx, vy)
    speed = np.hypot(ground, vz)
    gamma = np.where(speed > MIN_SPEED, np.degrees(np.arctan2(vz, ground)), np.nan)
    chi = np.where(ground > MIN_SPEED, np.degrees(np.arctan2(vy, vx)), np.nan)
    return gamma, chi


def aero_angles(d):
    """Angle of attack alpha and sideslip beta (deg) from body velocities."""
    u, v_right, w_down = d["u_mps"], -d["v_mps"], -d["w_mps"]
    speed = np.sqrt(u**2 + v_right**2 + w_down**2)
    ok = speed > MIN_SPEED
    alpha = np.where(ok, np.degrees(np.arctan2(w_down, u)), np.nan)
    ratio = np.clip(v_right / np.where(ok, speed, 1.0), -1.0, 1.0)
    beta = np.where(ok, np.degrees(np.arcsin(ratio)), np.nan)
    return alpha, beta


def finish(ax, ylabel, xlabel=None):
    ax.set(ylabel=ylabel, **({"xlabel": xlabel} if xlabel else {}))
    ax.grid(True, alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize="small")


def save(fig, out, name, written):
    fig.tight_layout()
    path = out / name
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)


def plot_euler(axes, d):
    t = d["t_s"]
    for ax, col, label in zip(axes, ["yaw_deg", "pitch_deg", "roll_deg"],
                              ["yaw ψ", "pitch θ", "roll φ"]):
        ax.plot(t, d[col], label=label)
        if col == "yaw_deg" and "yaw_sp_deg" in d:
            ax.plot(t, d["yaw_sp_deg"], "--", label="yaw setpoint")
        finish(ax, f"{label} [deg]")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", type=Path, help="flight log CSV")
    ap.add_argument("--out", type=Path, help="output folder (default: the CSV's)")
    args = ap.parse_args()
    d = load(args.csv)
    out = args.out or args.csv.parent
    out.mkdir(parents=True, exist_ok=True)
    t, written = d["t_s"], []
    tl = "time t [s]"

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 7))
    plot_euler(axes, d)
    axes[-1].set_xlabel(tl)
    fig.suptitle("Fig. 6: Yaw, pitch, roll")
    save(fig, out, "fig6_euler.png", written)

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(8, 8))
    for col, label in [("yaw_deg", "yaw ψ"), ("pitch_deg", "pitch θ"), ("roll_deg", "roll φ")]:
        axes[0].plot(t, d[col], label=label)
    finish(axes[0], "Euler angles [deg]")
    axes[0].set_title("Euler angles")
    gamma, chi = flight_angles(d)
    axes[1].plot(t, gamma, label="flight-path angle γ")
    axes[1].plot(t, chi, label="course χ")
    finish(axes[1], "flight angles [deg]")
    axes[1].set_title(f"Flight angles (γ: |V| > {MIN_SPEED} m/s, χ: ground speed > {MIN_SPEED} m/s)")
    if has(d, BODY_VEL):
        alpha, beta = aero_angles(d)
        axes[2].plot(t, alpha, label="angle of attack α")
        axes[2].plot(t, beta, label="sideslip β")
    else:
        axes[2].text(0.5, 0.5, "no body velocity columns (u_mps, v_mps, w_mps)",
                     ha="center", va="center", transform=axes[2].transAxes)
    finish(axes[2], "aerodynamic angles [deg]", tl)
    axes[2].set_title(f"Aerodynamic angles (|V| > {MIN_SPEED} m/s)")
    fig.suptitle("Fig. 7: Euler, flight and aerodynamic angles")
    save(fig, out, "fig7_angles.png", written)

    fig = plt.figure(figsize=(8, 7))
    ax = fig.add_subplot(projection="3d")
    x, y, z = d["x_m"], d["y_m"], d["z_m"]
    ax.plot(x, y, z, label="trajectory")
    if has(d, SETPOINT):
        ax.plot(d["x_sp_m"], d["y_sp_m"], d["z_sp_m"], "k--", lw=1, label="setpoint")
    ax.scatter(x[0], y[0], z[0], c="g", marker="o", s=40, label="start")
    ax.scatter(x[-1], y[-1], z[-1], c="r", marker="s", s=40, label="end")
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z (up) [m]")
    for setlim, v in [(ax.set_xlim, x), (ax.set_ylim, y)]:  # >= 2 m span, so
        mid = (np.nanmax(v) + np.nanmin(v)) / 2             # drift is not magnified
        half = max(1.0, (np.nanmax(v) - np.nanmin(v)) / 2 * 1.05)
        setlim(mid - half, mid + half)
    ax.legend(loc="upper left")
    ax.set_title("Fig. 8: 3-D trajectory")
    save(fig, out, "fig8_trajectory.png", written)

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 9))
    for c in "xyz":
        line, = axes[0].plot(t, d[f"{c}_m"], label=c)
        if f"{c}_sp_m" in d:
            axes[0].plot(t, d[f"{c}_sp_m"], "--", color=line.get_color(), label=f"{c} setpoint")
    finish(axes[0], "position [m]")
    axes[0].set_title("Position")
    for i, col in enumerate(ROTORS, 1):
        axes[1].plot(t, d[col], label=f"ω{i}")
    finish(axes[1], "rotor speed [rad/s]")
    axes[1].set_title("Rotor speeds")
    axes[2].plot(t, d["thrust_n"], label="thrust")
    finish(axes[2], "thrust [N]", tl)
    mass_ax = axes[2].twinx()
    mass_ax.plot(t, d["mass_kg"], "C1", label="mass")
    mass_ax.set_ylabel("mass [kg]")
    handles = axes[2].get_legend_handles_labels()[0] + mass_ax.get_legend_handles_labels()[0]
    axes[2].legend(handles=handles, loc="best", fontsize="small")
    axes[2].set_title("Total thrust and mass")
    fig.suptitle("Flight overview")
    save(fig, out, "overview.png", written)

    for p in written:
        print(p)


if __name__ == "__main__":
    main()
