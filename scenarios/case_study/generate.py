#!/usr/bin/env python3
"""Writes the paper's case-study scenarios (Jacob et al. 2012, §5): semisub_{8,16,30,63}.yaml.

The four models share the hull, the environment and the analysis; they differ in which lines they
carry (issue 6): 8 = the corner +-5 deg moorings, 16 = all moorings, 30 = all moorings + 14 risers
(7 per side), 63 = everything (16 moorings, 30 risers, 17 umbilicals). Run it from anywhere:
    python3 scenarios/case_study/generate.py
Every number below is either from the paper (Tables 2-3, §5) or fixed by issue 6; the comments say
which. The generated files are committed; re-run this after changing it.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))

DEPTH = 1800.0
RHO = 1025.0
G = 9.81

# Hull (paper Table 2): columns, pontoons, keel.
COLUMN_D = 20.74
COLUMN_XY = 34.03
PONTOON_D = 16.31
KEEL_Z = -26.0
DRAFT = 26.0

# Moorings (paper §5, issue 6): 4 per corner at corner +-5 and +-15 deg, fairleads on the column's
# outer face along the line's azimuth at z = -20 m, anchors 2280 m horizontally from the fairlead.
FAIRLEAD_Z = -20.0
ANCHOR_RADIUS = 2280.0
CORNERS_DEG = [45.0, 135.0, 225.0, 315.0]

# Flexible lines (issue 6): hang-offs on the pontoons' outer faces at z = -20 m, x evenly over
# [-30, 30] m; 24 on +y (15 risers, 9 umbilicals), 23 on -y (15 risers, 8 umbilicals); azimuths
# fanned evenly over +-30 deg about +-y; 2300 m long; bottom end on the seabed 1100 m away.
HANGOFF_Z = -20.0
FLEX_LENGTH = 2300.0
FLEX_REACH = 1100.0
SIDES = [(+1, 24, 9), (-1, 23, 8)]  # (side, lines, umbilicals)


def fmt(v):
    s = f"{v:.6f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(p):
    return "[" + ", ".join(fmt(c) for c in p) + "]"


def moorings():
    """16 taut legs: (name, corner index, offset deg, fairlead, anchor)."""
    out = []
    r = COLUMN_D / 2.0
    for ci, corner in enumerate(CORNERS_DEG):
        cx = COLUMN_XY * math.copysign(1.0, math.cos(math.radians(corner)))
        cy = COLUMN_XY * math.copysign(1.0, math.sin(math.radians(corner)))
        for off in (-15.0, -5.0, 5.0, 15.0):
            az = math.radians(corner + off)
            c, s = math.cos(az), math.sin(az)
            fair = (cx + r * c, cy + r * s, FAIRLEAD_Z)
            anchor = (fair[0] + ANCHOR_RADIUS * c, fair[1] + ANCHOR_RADIUS * s, -DEPTH)
            out.append((f"m{ci + 1}{'abcd'[[-15.0, -5.0, 5.0, 15.0].index(off)]}", ci, off, fair, anchor))
    return out


def flexibles():
    """47 flexible lines: (name, kind, side, index within its kind and side, hang-off, bottom)."""
    out = []
    pontoon_axis_z = KEEL_Z + PONTOON_D / 2.0
    # Outer face of the pontoon at z = -20 m: the circle of radius D/2 about the pontoon axis.
    dz = HANGOFF_Z - pontoon_axis_z
    face = math.sqrt((PONTOON_D / 2.0) ** 2 - dz * dz)
    for side, n, n_umb in SIDES:
        risers = umbs = 0
        for i in range(n):
            x = -30.0 + 60.0 * i / (n - 1)
            # Umbilicals spread evenly among the risers (Bresenham): position i is an umbilical when
            # floor((i + 1) u / n) steps up.
            is_umb = (i + 1) * n_umb // n > i * n_umb // n
            fan = -30.0 + 60.0 * i / (n - 1)
            az = math.radians(90.0 * side + fan * side)
            c, s = math.cos(az), math.sin(az)
            top = (x, side * (COLUMN_XY + face), HANGOFF_Z)
            bottom = (top[0] + FLEX_REACH * c, top[1] + FLEX_REACH * s, -DEPTH)
            if is_umb:
                kind, k = "umbilical", umbs
                umbs += 1
            else:
                kind, k = "riser", risers
                risers += 1
            tag = "p" if side > 0 else "s"  # port (+y) / starboard (-y)
            out.append((f"{'u' if is_umb else 'r'}{tag}{k + 1:02d}", kind, side, k, top, bottom))
    return out


def model_lines(n_lines):
    ms = moorings()
    fl = flexibles()
    if n_lines == 8:
        return [m for m in ms if abs(m[2]) == 5.0], []
    if n_lines == 16:
        return ms, []
    if n_lines == 30:
        # 7 risers per side: every other riser (1st, 3rd, ..., 13th).
        return ms, [f for f in fl if f[1] == "riser" and f[3] % 2 == 0 and f[3] < 14]
    if n_lines == 63:
        return ms, fl
    raise ValueError(n_lines)


LINE_TYPES = """line_types:
  # Paper Table 3. Chain: 2.8253 kN/m in air -> 288.0 kg/m; 2.4580 kN/m in water (the loader derives the
  # buoyancy diameter from the two). Cd/Ca for studless chain from DNV-OS-E301 (as taut_mooring.yaml).
  - {name: chain, diameter_m: 0.21, submerged_weight_N_m: 2458.0, mass_per_length_kg_m: 288.0,
     EA_N: 1.1e9, Cdn: 2.4, Cdt: 1.15, Can: 1.0, Cat: 0.5, compression: false}
  # Polyester: 0.3169 kN/m in air -> 32.30 kg/m; 0.0833 kN/m in water.
  - {name: polyester, diameter_m: 0.222, submerged_weight_N_m: 83.3, mass_per_length_kg_m: 32.30,
     EA_N: 4.80712e8, Cdn: 1.2, Cdt: 0.008, Can: 1.0, Cat: 0.0, compression: false}
  # fpsflow's flexible lines (issue 6; the paper does not give its risers): production riser with
  # contents 220 kg/m, umbilical 50 kg/m; buoyancy on the outer diameter; Cdn 1.2, Can 1.0.
  # Internal axial damping c (N = EA e + c de/dt, our choice): 50 % of critical for the highest axial
  # mode of a 5 m element, zeta = c / (L sqrt(EA m)) at omega = (2/L) sqrt(EA/m) (714 rad/s for the
  # riser, far above what dt = 0.01 s resolves), 5 % for a 50 m element; at wave frequencies its force is
  # c x strain rate, < 0.1 % of the dynamic tension. It damps the axial snap where a slack part of a riser
  # is pulled taut again, which nothing else damps (the 30-line model failed in it: docs/case-study.md).
  - {name: riser, diameter_m: 0.40, mass_per_length_kg_m: 220.0, EA_N: 7.0e8, axial_damping_Ns: 9.8e5,
     Cdn: 1.2, Cdt: 0.0, Can: 1.0, Cat: 0.0, compression: false}
  - {name: umbilical, diameter_m: 0.18, mass_per_length_kg_m: 50.0, EA_N: 3.0e8, axial_damping_Ns: 3.1e5,
     Cdn: 1.2, Cdt: 0.0, Can: 1.0, Cat: 0.0, compression: false}
"""


# The risers nearest the hull's ends at x = -30 m, one per side: their touchdown travels furthest in
# the +x drift; their profiles (positions and tension at every node) are written by `fpsflow run`.
PROFILED_LINES = ("rs01", "rp01")


def lines_yaml(n_lines):
    ms, fl = model_lines(n_lines)
    out = ["lines:"]
    for name, ci, off, fair, anchor in ms:
        out.append(f"  - name: {name}   # corner {CORNERS_DEG[ci]:g} deg {off:+g} deg")
        out.append(f"    anchor: {vec(anchor)}")
        out.append(f"    top: {vec(fair)}")
        out.append("    segments:   # from the anchor: 200 m chain, 2500 m polyester, 200 m chain")
        out.append("      - {type: chain,     length_m: 200,  element_length_m: 50}")
        out.append("      - {type: polyester, length_m: 2500, element_length_m: 50}")
        out.append("      - {type: chain,     length_m: 200,  element_length_m: 50}")
        out.append("    top_refinement: {length_m: 100, element_length_m: 5}")
        out.append("    touchdown_refinement: {length_m: 50, element_length_m: 5}")
    for name, kind, side, k, top, bottom in fl:
        out.append(f"  - name: {name}   # {kind}, {'+y' if side > 0 else '-y'} side")
        out.append(f"    anchor: {vec(bottom)}")
        out.append(f"    top: {vec(top)}")
        out.append(f"    segments: [{{type: {kind}, length_m: {fmt(FLEX_LENGTH)}, element_length_m: 50}}]")
        out.append("    top_refinement: {length_m: 100, element_length_m: 5}")
        # The touchdown point travels along a flexible line as the hull drifts: on the 30-line model
        # (mean surge 31 m) between 54 m below and 91 m above its static place (profiles of all 14
        # risers over 1200 s, WkC). The fine zone covers +-100 m, so the touchdown stays in 5 m
        # elements; with +-50 m it ran into the 50 m elements, where StC-condensed failed to converge.
        out.append("    touchdown_refinement: {length_m: 100, element_length_m: 5}")
        if name in PROFILED_LINES:
            out.append("    profile: true   # range graph of this riser (profile_/envelope_ files)")
    return "\n".join(out) + "\n"


ENVIRONMENT = """environment:
  depth_m: 1800
  water_density_kg_m3: 1025
  gravity_m_s2: 9.81
  # Triangular current (paper §5): 1.23 m/s at the surface falling linearly to 0 at the seabed, along +x,
  # read below the instantaneous surface (the paper's convention).
  current:
    profile:
      - {depth_m: 0,    speed_m_s: 1.23, direction_deg: 0}
      - {depth_m: 1800, speed_m_s: 0.0,  direction_deg: 0}
    reference: instantaneous_surface
  # Seabed: the defaults (vertical stiffness and damping, no friction). Coulomb friction 0.5 was tried on
  # the 30- and 63-line models (docs/case-study.md): it held the risers' grounded parts, but strong
  # coupling's Newton iteration then stalled on the light umbilicals' grounded nodes (63 lines, t = 0.08 s).
  waves:
    stretching: wheeler
    # Wave kinematics of the line nodes and hull strips summed every 0.1 s and interpolated (cubic Hermite
    # with exact time derivatives) in between. With it and Newton's contraction-estimate test (analysis
    # below) a full 1200 s 63-line WkC run took 269.8 s CPU against 684.2 s summing every step with the
    # increment test; the two differ by 5.9e-5 of the surge's std and <= 0.24 % of a tension's over
    # 700-1200 s (docs/performance.md §7, §7b, §10). 0 restores the per-step sums.
    kinematics_interval_s: 0.1
    # The line nodes' interval grows with depth, by powers of two up to 0.8 s, where the interpolation and
    # motion error bound at the node's depth stays within the surface bound at 0.1 s: 4.2x fewer node
    # samples; 30 s against the uniform grid: surge 1.7e-6 of its std, tensions <= 7e-4 of theirs
    # (docs/performance.md §18).
    kinematics_interval_max_s: 0.8
    # JONSWAP Hs 7.16 m, Tp 14.78 s along +x (paper §5). gamma = 2.0: the paper does not state it; 2.0 is
    # the usual Campos Basin value for this 100-year sea (our choice, stated). The paper's equal period
    # intervals, 200 components over the automatic range, fixed seed.
    spectra:
      - {type: jonswap, Hs_m: 7.16, Tp_s: 14.78, gamma: 2.0, direction_deg: 0, components: 200,
         discretisation: equal_period, seed: 2012}
"""


def analysis_yaml(start):
    return f"""analysis:
  integrator: {{type: hht, alpha: -0.1}}
  dt_s: 0.01
  duration_s: 1200
  ramp_s: 700          # paper §5: loads ramped over 700 s
  output_interval_s: 0.5
  start: {start}       # catenary = the paper's timing runs (no static pre-analysis); statics = equilibrium first
  coupling: {{type: wkc, line_substeps: 1}}
  # The paper's fixed step, except where Newton fails: such a step is halved, at most 4 times (to
  # 0.625 ms), and the run goes on at 0.01 s; the cuts are counted in summary.json and Table 4. They
  # happen where a slack stretch of a riser is pulled taut again (docs/case-study.md). The same setting
  # for every coupling keeps the runs comparable.
  # Newton stops when the estimated error of the iterate (contraction x last increment) is below 1e-6 m,
  # one iteration earlier than the increment test in most steps, with the same error bound
  # (docs/performance.md §10). The lines' own steps (WkC) keep their factorisation across steps and
  # start from the acceleration extrapolated quadratically: a full 1200 s 63-line WkC run took 169.8 s
  # CPU against 209.0 s without, 6e-8 m RMS apart in surge and <= 1.9e-4 of a tension's std
  # (docs/performance.md §12, §13). StC has no line iterations of its own; there the two would be slower.
  # The lines' residual test is at 1e-4 of a line's largest nodal weight (5 N on a chain node) instead of
  # 1e-6 (0.05 N): the 1e-6 test held 76 % of the lines' steps for a second correction whose estimated
  # displacement error was already ~1e-10 m. Full 1200 s 63-line WkC against 1e-6: 20 % fewer Newton
  # iterations, 1.4e-7 m RMS apart in surge, <= 1.3e-3 of a tension's std (docs/performance.md §16).
  # Strong coupling's residual test (the whole coupled system, against the largest of the lines' reference
  # loads) likewise at 1e-4: 30 s of StC-condensed took 2.61 iterations a step instead of 3.17, surge 3e-8 m
  # RMS and tensions <= 2.7e-5 of their std apart (docs/performance.md §20). With the seabed tangent refresh
  # (§19) StC also keeps its factorisation across steps and starts from the linearly extrapolated
  # acceleration: 30 s, 17 % fewer instructions, surge 2.6e-6 m and tensions <= 2.2e-4 of their std apart.
  newton: {{max_step_cuts: 4, convergence_test: contraction_estimate, residual_tolerance: 1.0e-4,
           keep_tangent: true, predictor: linear_acceleration,
           lines: {{keep_tangent: true, predictor: quadratic_acceleration, residual_tolerance: 1.0e-4}}}}
"""


def dnv_rough_cd(k_m, d_m):
    """DNV-RP-C205 (2010) §6.7.2: steady-flow drag of a rough circular cylinder at supercritical Re,
    Cd = (29 + 4 log10(k/D)) / 20 for 1e-4 < k/D < 1e-2 (0.65 smooth below, 1.05 above)."""
    r = k_m / d_m
    if r < 1e-4:
        return 0.65
    if r > 1e-2:
        return 1.05
    return (29.0 + 4.0 * math.log10(r)) / 20.0


MARINE_GROWTH_K = 0.05  # m: hard marine growth roughness (our choice; DNV-RP-C205 Table 6-1 range)
CD_COLUMN = round(dnv_rough_cd(MARINE_GROWTH_K, COLUMN_D), 3)
CD_PONTOON = round(dnv_rough_cd(MARINE_GROWTH_K, PONTOON_D), 3)
CD_AXIAL = 1.0   # flat ends in axial flow (column bottoms, pontoon ends): our choice, about a disc's
COLUMN_TOP_Z = 40.5 - DRAFT  # hull height 40.5 m (Table 2) above the keel
NOMINAL_VOLUME = 57818.0 / 1.025  # m^3: 57 818 t of seawater at 1.025 t/m^3


def pontoon_length():
    """Equivalent pontoon length: columns over the full draft plus two pontoons give the nominal
    displaced volume exactly (the strips of overlapping members both count, as Morison models do)."""
    col = 4 * math.pi * COLUMN_D ** 2 / 4 * DRAFT
    return (NOMINAL_VOLUME - col) / (2 * math.pi * PONTOON_D ** 2 / 4)


def hull_yaml():
    L = pontoon_length()
    zc = KEEL_Z + PONTOON_D / 2
    out = [
        "hull:",
        "  name: hull",
        "  # The mass is set so that the hull floats at the paper's 26 m draft with this model's lines",
        "  # attached (issue 6): weight = buoyancy at the rest pose + the lines' static vertical pull.",
        "  mass_kg: balance",
        "  # Paper Table 2: CG (0.4034, 0.5575, 24.00) m above the keel at midship -> z = 24 - 26 = -2 m;",
        "  # radii of gyration 35 m (roll, pitch), 37 m (yaw).",
        "  cg_m: [0.4034, 0.5575, -2.0]",
        "  radii_of_gyration_m: [35, 35, 37]",
        "  # Hydrostatics from the members' exact submerged geometry (nonlinear); the potential flow gives",
        "  # the first-order loads (radiation with memory, excitation) and the mean drift, the members",
        "  # their viscous drag only (scenarios/README.md, hull).",
        "  hydrostatics_model: members",
        "  # Equivalent cylinders (issue 6): the four columns over the full draft (keel to the deck at",
        f"  # z = {fmt(COLUMN_TOP_Z)} m) and two pontoons of length {L:.2f} m centred at x = 0, so the displaced",
        f"  # volume is the nominal 57 818 t / 1.025 = {NOMINAL_VOLUME:.0f} m^3 (the exact union is 56 248 m^3,",
        "  # tests/data/wamit/README.md) and the waterplane is the four columns.",
        f"  # Drag: DNV-RP-C205 §6.7.2 rough cylinder, k = {MARINE_GROWTH_K} m marine growth: Cd = (29 + 4 log10(k/D))/20",
        f"  # = {CD_COLUMN} (columns), {CD_PONTOON} (pontoons); flat ends Cd_axial = {CD_AXIAL}. Ca = 1.0 (DNV, circular",
        "  # section) is not used: the potential flow supplies the added mass.",
        "  members:",
    ]
    for sx, sy, tag in ((1, 1, "ne"), (-1, 1, "nw"), (-1, -1, "sw"), (1, -1, "se")):
        x, y = sx * COLUMN_XY, sy * COLUMN_XY
        out.append(f"    - {{name: column_{tag}, end_a_m: {vec((x, y, KEEL_Z))}, end_b_m: {vec((x, y, COLUMN_TOP_Z))},")
        out.append(f"       diameter_m: {COLUMN_D}, Cd_normal: {CD_COLUMN}, Ca_normal: 1.0, Cd_axial: {CD_AXIAL},")
        out.append("       cap_a: true, cap_b: false, strip_length_m: 2.0}")
    for sy, tag in ((1, "north"), (-1, "south")):
        y = sy * COLUMN_XY
        out.append(f"    - {{name: pontoon_{tag}, end_a_m: {vec((-L / 2, y, zc))}, end_b_m: {vec((L / 2, y, zc))},")
        out.append(f"       diameter_m: {PONTOON_D}, Cd_normal: {CD_PONTOON}, Ca_normal: 1.0, Cd_axial: {CD_AXIAL},")
        out.append("       cap_a: true, cap_b: true, strip_length_m: 2.0}")
    out += [
        "  # The paper's hull computed with a panel code (HAMS first order, Nemoh mean drift of the RESTRAINED",
        "  # hull: the free-floating set used assumed mass properties); provenance in tests/data/wamit/README.md.",
        "  potential_flow:",
        "    radiation_file: ../../tests/data/wamit/semisub_jacob2012.1",
        "    excitation_file: ../../tests/data/wamit/semisub_jacob2012_allheadings_by_symmetry.3",
        "    drift_file: ../../tests/data/wamit/semisub_jacob2012_restrained.9",
        "    ulen_m: 1.0",
        "    bem_water_density_kg_m3: 1025",
        "    bem_gravity_m_s2: 9.80665   # HAMS's g (.3); the .9 used 9.81: 0.035 % on the drift",
        "    origin_m: [0, 0, 0]",
        "    radiation: {model: memory, truncation_s: 60}",
        "    drift: newman               # mean and slowly varying drift (Newman's approximation)",
    ]
    return "\n".join(out) + "\n"


def scenario(n_lines, start):
    ms, fl = model_lines(n_lines)
    kinds = f"{len(ms)} taut-leg moorings"
    if fl:
        r = sum(1 for f in fl if f[1] == "riser")
        kinds += f", {r} risers, {len(fl) - r} umbilicals"
    head = [
        f"# Generated by scenarios/case_study/generate.py: do not edit by hand (edit the generator and re-run).",
        f"# The reference paper's case study (Jacob et al. 2012, §5; DESIGN.md §4; issue 6): {n_lines} lines.",
        f"name: semisub_{n_lines}{'' if start == 'catenary' else '_statics'}",
        "description: >-",
        f"  Semisubmersible of Jacob et al. (2012) in 1800 m with {kinds}; JONSWAP Hs 7.16 m Tp 14.78 s and a",
        f"  triangular current along +x; 1200 s at dt 0.01 s, loads ramped over 700 s; start: {start}.",
        "",
    ]
    return "\n".join(head) + ENVIRONMENT + "\n" + LINE_TYPES + "\n" + lines_yaml(n_lines) + "\n" + hull_yaml() + \
        "\n" + analysis_yaml(start)


def main():
    for n in (8, 16, 30, 63):
        for start, suffix in (("catenary", ""), ("statics", "_statics")):
            path = os.path.join(HERE, f"semisub_{n}{suffix}.yaml")
            with open(path, "w") as f:
                f.write(scenario(n, start))
            print("wrote", os.path.relpath(path))


if __name__ == "__main__":
    main()
