"""The figure index of ``report.md``: one line per figure of ``ride-opt reproduce``, the question it answers."""


from __future__ import annotations

import fnmatch
import os
import re

#: file-name pattern -> (thesis figure, the question the figure answers)
FIGURE_QUESTIONS = (
    ("fig3_2_road_psd.png", "Fig. 3.2",
     "Do the generated smooth-highway and gravel profiles have their target PSD over 0.25-50 Hz?"),
    ("fig3_4_3_5_bump.png", "Fig. 3.4/3.5",
     "On the §3.4.2 bump, how do the sprung masses and axles of the stiffened model (Table G.1) respond, "
     "and does the time simulation reproduce an independent integration (peaks in the table)?"),
    ("fig4_5_seat_rms_smooth_highway.png", "Fig. 4.5",
     "In which 1/3-octave bands does the baseline seat approach the ISO 2631:1974 boundaries on the smooth highway?"),
    ("fig4_6_seat_rms_roads.png", "Fig. 4.6",
     "How much rougher is the seat's spectrum on gravel at 40 mph than on the smooth highway at 60 mph?"),
    ("fig4_7_strokes_*.png", "Fig. 4.7",
     "Does the passive seat reach its bump stops (±7.5 cm), and how large are the cab strokes?"),
    ("fig4_11_4_12_plates_and_channels.png", "Fig. 4.11/4.12",
     "How much flange plate (and mass), or which standard channel, raises the frame beaming to 10.5 Hz?"),
    ("fig4_13_4_14_frame_beaming_*.png", "Fig. 4.13/4.14",
     "Does a stiffer tractor frame (higher beaming frequency) improve the seat ride, with and without added mass?"),
    ("fig4_15_cab_damping_*.png", "Fig. 4.15",
     "Which front/rear cab damping minimises the seat's weighted RMS of the fully suspended cab?"),
    ("fig4_16_cab_damping_*.png", "Fig. 4.16",
     "Which cab damping is best on gravel, where low damping drives the seat into its bump stops (circles)?"),
    ("fig4_14_frame_beaming_gravel.png", "Fig. 4.14",
     "Does a stiffer tractor frame help on gravel as on the smooth highway?"),
    ("fig4_19_4_20_mount_map_rear_cab.png", "Fig. 4.19/4.20",
     "Where should the rear-suspended cab's mounts go, relative to the frame's beaming nodes?"),
    ("fig4_22_rear_cab_before_after.png", "Fig. 4.22",
     "Which bands, vertical and fore-aft, do the optimal rear-cab mounts improve, and by how much overall?"),
    ("fig4_23_4_24_mount_map_full_cab.png", "Fig. 4.23/4.24",
     "Where should the fully suspended cab's mounts go?"),
    ("fig4_26_full_cab_before_after.png", "Fig. 4.26",
     "Which bands do the optimal full-cab mounts improve, vertical and fore-aft?"),
    ("fig5_9_strokes_skyhook_gravel.png", "Fig. 5.9",
     "Does the skyhook seat hit its bump stops on gravel at 40 mph?"),
    ("fig5_19_controllers_*.png", "Fig. 5.19",
     "Which seat controller (LQG, MPC variants, FSO1/FSO2 included) isolates best on the smooth highway, "
     "in which bands, and at what stroke?"),
    ("fig5_21_controllers_*.png", "Fig. 5.21",
     "Which seat controller isolates best on gravel at 40 mph, where bump-stop impacts decide, in which bands, "
     "and at what stroke?"),
    ("fig5_40_strokes_quadrant_gravel.png", "Fig. 5.40",
     "Does the quadrant seat hit its bump stops on gravel at 40 mph?"),
    ("gravel_seed_ensemble.png", "Fig. 5.21 over seeds",
     "How much does each controller's gravel result (weighted vertical RMS, change vs passive) vary over the "
     "road seeds, and is its mean change significant (95 % Student-t CI, paired by seed)?"),
)


def figure_question(name: str) -> tuple[str, str] | None:
    """``(thesis figure, question)`` of a figure file name, or ``None`` if it is not indexed."""
    for pattern, fig, question in FIGURE_QUESTIONS:
        if fnmatch.fnmatch(name, pattern):
            return fig, question
    return None


def figure_index_lines(fig_dir: str, link_prefix: str = "figures/") -> list[str]:
    """Markdown lines of the figure index: one line per PNG in ``fig_dir``.

    Figures without an entry in :data:`FIGURE_QUESTIONS` are listed as such, not dropped.
    """
    if not os.path.isdir(fig_dir):
        return []
    natural = lambda n: [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", n)]  # noqa: E731  fig4_5 < fig4_22
    names = sorted((f for f in os.listdir(fig_dir) if f.endswith(".png")), key=natural)
    if not names:
        return []
    out = ["## Figure index", "", "| figure | thesis | question it answers |", "|---|---|---|"]
    for n in names:
        fig, question = figure_question(n) or ("-", "(not indexed)")
        out.append(f"| [{n}]({link_prefix}{n}) | {fig} | {question} |")
    return out + [""]
