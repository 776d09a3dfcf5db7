# Dual-rotor model of the virtual rig: the rigid-flexible coupling model of
# Ma, Dong, Liu, Han (../shared/paper): four rigid discs, five elastic supports
# (B4 = inter-shaft bearing), a coupling, a flexible LP-turbine shaft; 16 DOF.
#
# Every parameter is {value, unit, meaning}; SI units; the loader checks the
# unit string and the range. Axial positions x are measured from the front of
# the rig towards the LP turbine. The paper's distances follow from them:
#   a1 = B1D1 = 0.05   c1 = C1D1 = 0.10   L_c = C1C2 = 0.20   c2 = C2D2 = 0.55
#   a2 = B2D2 = 0.50   a5 = B5D2 = 0.30   L_l = B2B5 = 0.80 (flexible LPT shaft)
#   a3 = B3D3 = 0.01   L_h = D3D4 = 0.25  a34 = D4B4 = 0.05  a41 = B4D2 = 0.10  (m)
#
# The paper gives no parameter table. This is a scaled laboratory rig with the
# paper's structure (dynamic similarity keeps the prototype's mass ratios: a
# heavy overhung fan, a light HP spool). Plausibility:
#  - discs: steel discs/drums, Jp = m r²/2 and Jd = m r²/4 + m h²/12 for radius r
#    and axial length h (fan r≈0.19 m, h≈0.2 m; LPT r≈0.13 m; HPC drum of nine
#    stages r≈0.11 m, h≈0.25 m; HPT r≈0.13 m);
#  - shafts: steel, E = 206 GPa; LPT shaft EI = 8.0e3 N·m² is a solid Ø30 mm
#    shaft; coupling EI = 1.5e4 N·m² a Ø35 mm solid quill; HP shaft EI = 2.9e5 N·m²
#    a Ø80/60 mm tube;
#  - supports: squirrel-cage elastic supports of scaled rigs are 1e5..1e7 N/m
#    (B2, B3, B5, B4 here), a hard-mounted ball-bearing pedestal ~1e8 N/m (B1);
#    support damping 200 N·s/m (squeeze-film-free cages: modal damping ≈ 2.7 %).
# Allowed ranges (the loader refuses anything outside, naming key, value, unit and
# range; rig_nodes/model/config.py says why each is plausible for a laboratory or
# aero-engine rotor): x 0..10 m; mass 1e-3..1e4 kg; inertias 1e-7..1e5 kg*m^2 with
# Jp <= 2 Jd and sqrt(J/m) 1 mm..3 m; ky, kz 1e3..1e10 N/m; k_theta 1..1e9 N*m/rad;
# damping 0..1e6 N*s/m; EI 1..1e10 N*m^2; speed_ratio -10..10 with |ratio| >= 0.1
# (negative: counter-rotating HP); unbalance 0..10 kg*m
# and U/m <= 10 mm; phase -360..360 deg; probe offset -2..2 m. The built model must
# also be a rotor: first natural frequency 1 Hz..10 kHz, highest/lowest <= 1e7
# (rig_nodes/model/plausibility.py). FE section: fe_config.py.
# Calibration (`rig calibrate`): B3 and B4 were tuned so that the first two
# forward-whirl crossings of the 1×LP line, HP running at speed_ratio × LP,
# are Table 1's 3528 and 4524 r/min; the other stiffnesses were chosen so the
# first three modes have the characters of Section 3.

# HP speed law: HP = speed_ratio x LP (negative: counter-rotating HP spool), or instead
# hp_speed_table: {lp_rpm: [...], hp_rpm: [...]} (HP(LP) in r/min, linear between points).
speed_ratio: {value: 1.5, unit: "1", meaning: "HP/LP speed ratio of the co-rotating engine (HP = ratio x LP)"}

# Rigid discs (bodies) in DOF order, each on the LP or the HP rotor (paper Eqs. 1-3).
discs:
  D1:
    rotor: LP
    x: {value: 0.10, unit: m, meaning: "axial position of the fan/LPC disc centre"}
    mass: {value: 12.0, unit: kg, meaning: "fan/LPC mass (four fan stages lumped)"}
    diametral_inertia: {value: 0.15, unit: "kg*m^2", meaning: "fan/LPC diametral moment of inertia"}
    polar_inertia: {value: 0.22, unit: "kg*m^2", meaning: "fan/LPC polar moment of inertia"}
  D2:
    rotor: LP
    x: {value: 0.95, unit: m, meaning: "axial position of the LPT disc centre"}
    mass: {value: 10.0, unit: kg, meaning: "LPT disc mass"}
    diametral_inertia: {value: 0.08, unit: "kg*m^2", meaning: "LPT diametral moment of inertia"}
    polar_inertia: {value: 0.09, unit: "kg*m^2", meaning: "LPT polar moment of inertia"}
  D3:
    rotor: HP
    x: {value: 0.55, unit: m, meaning: "axial position of the HPC drum centre"}
    mass: {value: 10.0, unit: kg, meaning: "HPC mass (nine compressor stages lumped)"}
    diametral_inertia: {value: 0.09, unit: "kg*m^2", meaning: "HPC diametral moment of inertia"}
    polar_inertia: {value: 0.065, unit: "kg*m^2", meaning: "HPC polar moment of inertia"}
  D4:
    rotor: HP
    x: {value: 0.80, unit: m, meaning: "axial position of the HPT disc centre"}
    mass: {value: 6.0, unit: kg, meaning: "HPT disc mass"}
    diametral_inertia: {value: 0.03, unit: "kg*m^2", meaning: "HPT diametral moment of inertia"}
    polar_inertia: {value: 0.05, unit: "kg*m^2", meaning: "HPT polar moment of inertia"}

# Elastic supports to ground. B1 acts on the D1 body, B2 and B5 on the D2 body
# (they are the ends of the flexible LPT shaft), B3 on the D3 body.
supports:
  B1:
    disc: D1
    x: {value: 0.05, unit: m, meaning: "plane of the fan front support"}
    ky: {value: 2.0e8, unit: N/m, meaning: "B1 stiffness in y (hard-mounted ball bearing)"}
    kz: {value: 2.0e8, unit: N/m, meaning: "B1 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B1 viscous damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B1 viscous damping in z"}
  B2:
    disc: D2
    x: {value: 0.45, unit: m, meaning: "plane of the combined supports 2+3 (front end of the LPT shaft)"}
    ky: {value: 2.8e5, unit: N/m, meaning: "B2 stiffness in y (squirrel cage)"}
    kz: {value: 2.8e5, unit: N/m, meaning: "B2 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B2 viscous damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B2 viscous damping in z"}
  B3:
    disc: D3
    x: {value: 0.54, unit: m, meaning: "plane of the HP front support"}
    ky: {value: 1.39208e6, unit: N/m, meaning: "B3 stiffness in y (squirrel cage; calibrated)"}
    kz: {value: 1.39208e6, unit: N/m, meaning: "B3 stiffness in z (calibrated)"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B3 viscous damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B3 viscous damping in z"}
  B5:
    disc: D2
    x: {value: 1.25, unit: m, meaning: "plane of the LPT rear support (rear end of the LPT shaft)"}
    ky: {value: 4.2e5, unit: N/m, meaning: "B5 stiffness in y (squirrel cage)"}
    kz: {value: 4.2e5, unit: N/m, meaning: "B5 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B5 viscous damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B5 viscous damping in z"}

# Inter-shaft (intermediate) roller bearing between the D2 body (LP) and the
# D4 body (HP) at one plane.
inter_shaft_bearing:
  B4:
    lp_disc: D2
    hp_disc: D4
    x: {value: 0.85, unit: m, meaning: "plane of the inter-shaft bearing"}
    ky: {value: 2.98957e6, unit: N/m, meaning: "B4 radial stiffness in y (roller bearing; calibrated)"}
    kz: {value: 2.98957e6, unit: N/m, meaning: "B4 radial stiffness in z (calibrated)"}
    k_theta: {value: 2.0e4, unit: "N*m/rad", meaning: "B4 angular stiffness against LP-HP misalignment"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B4 viscous damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B4 viscous damping in z"}

# Beam connectors (Eq. 7): massless Euler-Bernoulli beams between a point of one
# body and a point of another body of the same rotor (x defaults to the disc centre).
connectors:
  # The coupling between the fan rotor and the LPT rotor: C1 on the D1 body, C2 on
  # the D2 body.
  coupling:
    end1:
      disc: D1
      x: {value: 0.20, unit: m, meaning: "coupling end C1 (fan side)"}
    end2:
      disc: D2
      x: {value: 0.40, unit: m, meaning: "coupling end C2 (LPT side)"}
    EI: {value: 1.5e4, unit: "N*m^2", meaning: "coupling bending stiffness E_c I_c"}
  hp_shaft:
    end1: {disc: D3}
    end2: {disc: D4}
    EI: {value: 2.9e5, unit: "N*m^2", meaning: "HP shaft bending stiffness E_g I_g (beam D3-D4)"}

# Flexible shaft stations (Eq. 8): a shaft pinned at the planes of two supports,
# carrying a disc between them, in parallel with those supports.
flexible_shafts:
  lpt_shaft:
    disc: D2
    start_support: B2
    end_support: B5
    EI: {value: 8.0e3, unit: "N*m^2", meaning: "LPT shaft bending stiffness E_s I_s (pinned at B2 and B5)"}

# Default unbalance of the rig: amount U = m·e and heavy-spot angle from the
# keyphasor mark (in the spin direction). LP unbalances excite 1xLP, HP ones 1xHP.
unbalance:
  - disc: D2
    amount: {value: 1.0e-4, unit: "kg*m", meaning: "LPT unbalance (10 g at 10 mm)"}
    phase: {value: 0.0, unit: deg, meaning: "LPT heavy-spot angle"}
  - disc: D4
    amount: {value: 5.0e-5, unit: "kg*m", meaning: "HPT unbalance (5 g at 10 mm)"}
    phase: {value: 90.0, unit: deg, meaning: "HPT heavy-spot angle"}

# Proximity-probe stations: an x probe along +y and a y probe along +z at the
# plane `offset` from the disc centre. Channels: <name>_x, <name>_y (um).
probes:
  - {name: D1, disc: D1, offset: {value: 0.0, unit: m, meaning: "probe plane at the fan disc"}}
  - {name: D2, disc: D2, offset: {value: 0.0, unit: m, meaning: "probe plane at the LPT disc"}}
  - {name: D3, disc: D3, offset: {value: 0.0, unit: m, meaning: "probe plane at the HPC"}}
  - {name: D4, disc: D4, offset: {value: 0.0, unit: m, meaning: "probe plane at the HPT disc"}}

# ---------------------------------------------------------------------------
# Beam finite-element model (`--model fe`, rig_nodes/model/fe.py; paper
# Section 4.2): Timoshenko shaft elements (shear, rotary inertia, gyroscopics,
# consistent mass) on a line of 4-DOF nodes per rotor. Discs, supports, B4,
# probes and unbalance above are shared; this section adds the shafts.
#
# How the lumped (rigid-flexible) model maps onto beams, so that the FE is a
# second opinion on the *same* rig (same static stiffness at the disc DOFs,
# same total mass per rotor, same disc inertias); `rig validate` prints the numbers.
#  - Rigid in the lumped model -> "rigid_link" tubes: the fan shaft B1-C1 with
#    D1, the LPT rotor body C2-B5 with D2, the HPC hub B3-D3 and the HPT hub
#    D4-B4. Ten times steel's modulus, 1/1000 of its density (0.15 kg in all):
#    these bodies' mass and inertia are already the discs'.
#  - Massless Euler-Bernoulli beams in the lumped model (coupling C1-C2,
#    E_c I_c; HP shaft D3-D4, E_g I_g) -> steel Timoshenko tubes, wall ratio
#    d_i/d_o = 0.9, outer diameters fitted by rig_nodes.model.fe_fit.fit_sections
#    so that the FE stiffness statically condensed (Guyan) to the 16 disc DOFs
#    matches the lumped K as closely as possible (result under fit: below).
#  - The flexible LPT shaft of Eq. 8 is pinned at the B2 and B5 planes with its
#    chord on the bearing line and acts on D2 in parallel with B2 and B5. Its
#    strain energy is R2² a2³/(6 E_s I_s) + R5² a5³/(6 E_s I_s) (the moment on
#    the B2 side of D2 depends only on the B2 reaction R2, on the B5 side only
#    on R5), i.e. exactly two springs 3 E_s I_s/a2³ = 1.92e5 N/m at B2 and
#    3 E_s I_s/a5³ = 8.89e5 N/m at B5 acting on the rigid D2 body.
#    lpt_shaft: equivalent_bearings puts them into the FE bearings (B2 4.72e5,
#    B5 1.309e6 N/m; damping unchanged) and keeps the LPT rotor rigid: the
#    lumped statics, exactly (so the FE's B2/B5 stiffness is NOT the config's
#    k_b2, k_b5; the bearing-force channels still carry the same forces).
#  - Mass (shaft_mass: from_discs): the lumped model puts each rotor's whole
#    mass into its discs (Eq. 1 has disc terms only), i.e. the rigid bodies and,
#    as a lumped-mass model does, half of each beam at either end. The FE
#    spreads that mass along the shafts: each section's steel mass is taken out
#    of the discs named in its mass_from (equally), so each rotor keeps its
#    lumped total mass; Jd and Jp of the discs are the config's.
#    shaft_mass: added keeps the config's disc masses and adds the shafts on
#    top (a heavier rig than the lumped one: -6 % on mode 1).
# What cannot be matched: a physical LPT shaft in *series* with the config's
# B2/B5 (lpt_shaft: series_shaft plus a flexible B2-B5 section) is softer than
# either alone, far below the lumped model's parallel sum (mode 1 -48 %); and no
# Timoshenko tube matches an Euler-Bernoulli beam in every direction: the short,
# fat HP shaft (L/D = 2.4) keeps a softer S-bending and a stiffer end-tilt
# direction (see fit: below), which moves the HP rotor's own bending mode (HP
# alone, mode 3, ~1 kHz) by +12 %.
fe:
  mesh:
    lp_nodes: {value: 30, unit: "1", meaning: "FE nodes on the LP rotor (paper: 30 nodes, 29 shaft segments)"}
    hp_nodes: {value: 12, unit: "1", meaning: "FE nodes on the HP rotor (paper: 12 nodes, 11 shaft segments)"}
  reduction_modes: {value: 12, unit: "1", meaning: "standstill modes per bending plane kept (with the disc static shapes) in the basis of modal/Campbell/unbalance solves; 0 = full model"}
  lpt_shaft: equivalent_bearings   # or series_shaft (see above)
  shaft_mass: from_discs           # or added (see above)
  materials:
    steel:
      E: {value: 2.06e11, unit: Pa, meaning: "Young's modulus of the shaft steel"}
      nu: {value: 0.3, unit: "1", meaning: "Poisson's ratio (G = E/(2(1+nu)))"}
      density: {value: 7850.0, unit: "kg/m^3", meaning: "density of the shaft steel"}
    rigid_link:
      E: {value: 2.06e12, unit: Pa, meaning: "modulus of the near-rigid hubs (10 x steel)"}
      nu: {value: 0.3, unit: "1", meaning: "Poisson's ratio of the hubs"}
      density: {value: 7.85, unit: "kg/m^3", meaning: "density of the hubs (1/1000 of steel: their mass is in the discs)"}
  # Result of fe_fit.fit_sections(coupling, hp_shaft) with the diameters below: the
  # eigenvalues of (K_FE condensed to the disc DOFs, K_lumped) per plane are
  # 0.646, 0.848, 0.999, 1.000, 1.000, 1.000, 1.172, 1.379 (1 = identical statics).
  # 0.646: HP shaft S-bending (D3, D4 tilting alike), softened by shear (Φ = 1.1
  # over the 0.25 m tube, L/D = 2.4); 1.379: D3 tilting alone, which the fit
  # stiffens in exchange. 0.848 / 1.172: the same trade-off in the coupling
  # (Φ = 0.4). An Euler-Bernoulli beam has no shear: one diameter cannot match both.
  fit:
    stiffness_ratio_min: {value: 0.64597, unit: "1", meaning: "smallest generalised eigenvalue of (K_FE condensed, K_lumped) after the fit"}
    stiffness_ratio_max: {value: 1.37861, unit: "1", meaning: "largest generalised eigenvalue of (K_FE condensed, K_lumped) after the fit"}
  lp_sections:
    - name: fan_shaft
      mass_from: [D1]
      material: rigid_link
      x_start: {value: 0.05, unit: m, meaning: "fan shaft starts at the B1 plane"}
      x_end: {value: 0.20, unit: m, meaning: "fan shaft ends at the coupling end C1"}
      outer_diameter: {value: 0.15, unit: m, meaning: "fan shaft outer diameter (rigid in the lumped model)"}
      inner_diameter: {value: 0.0, unit: m, meaning: "fan shaft inner diameter"}
    - name: coupling
      mass_from: [D1, D2]
      material: steel
      x_start: {value: 0.20, unit: m, meaning: "coupling from C1"}
      x_end: {value: 0.40, unit: m, meaning: "coupling to C2"}
      outer_diameter: {value: 0.0477985, unit: m, meaning: "coupling tube outer diameter (fitted by fe_fit.fit_sections)"}
      inner_diameter: {value: 0.0430187, unit: m, meaning: "coupling tube inner diameter (0.9 x outer; the fit keeps the ratio)"}
    - name: lpt_rotor
      mass_from: [D2]
      material: rigid_link
      x_start: {value: 0.40, unit: m, meaning: "LPT rotor body from C2"}
      x_end: {value: 1.25, unit: m, meaning: "LPT rotor body to the B5 plane"}
      outer_diameter: {value: 0.15, unit: m, meaning: "LPT rotor body outer diameter (rigid D2 body of the lumped model)"}
      inner_diameter: {value: 0.0, unit: m, meaning: "LPT rotor body inner diameter"}
  hp_sections:
    - name: hpc_hub
      mass_from: [D3]
      material: rigid_link
      x_start: {value: 0.54, unit: m, meaning: "HPC hub from the B3 plane"}
      x_end: {value: 0.55, unit: m, meaning: "HPC hub to the D3 centre"}
      outer_diameter: {value: 0.15, unit: m, meaning: "HPC hub outer diameter (rigid D3 body)"}
      inner_diameter: {value: 0.0, unit: m, meaning: "HPC hub inner diameter"}
    - name: hp_shaft
      mass_from: [D3, D4]
      material: steel
      x_start: {value: 0.55, unit: m, meaning: "HP shaft from D3"}
      x_end: {value: 0.80, unit: m, meaning: "HP shaft to D4"}
      outer_diameter: {value: 0.103565, unit: m, meaning: "HP shaft tube outer diameter (fitted by fe_fit.fit_sections)"}
      inner_diameter: {value: 0.0932082, unit: m, meaning: "HP shaft tube inner diameter (0.9 x outer; the fit keeps the ratio)"}
    - name: hpt_hub
      mass_from: [D4]
      material: rigid_link
      x_start: {value: 0.80, unit: m, meaning: "HPT hub from D4"}
      x_end: {value: 0.85, unit: m, meaning: "HPT hub to the B4 plane"}
      outer_diameter: {value: 0.15, unit: m, meaning: "HPT hub outer diameter (rigid D4 body)"}
      inner_diameter: {value: 0.0, unit: m, meaning: "HPT hub inner diameter"}
