# A dual rotor of another topology than the paper's: three discs on the LP rotor
# (fan, LP compressor, LP turbine) joined by two shafts, two discs on the HP
# rotor, and two inter-shaft bearings. It shows what a user writes to describe
# their own rotor (names are free; every part says which body it acts on):
#
#   LP:  FAN ==shaft_fan== LPC ==shaft_lpt=========== LPT
#        B1                 B2  IB1              IB2       B5
#   HP:                     B3 HPC ===hp_shaft=== HPT
#
# Rigid bodies (discs) with their supports: FAN on B1, LPC on B2, LPT on B5,
# HPC on B3; HPT held by IB2 and the HP shaft only. Connectors are massless
# Euler-Bernoulli beams between points of two bodies of one rotor (x of an end
# defaults to the disc centre). The inter-shaft bearings IB1 (LPC-HPC) and IB2
# (LPT-HPT) tie the rotors. HP co-rotates at 1.3 x LP.
# Ranges and units as in config/rotor.yaml (rig_nodes/model/config.py).

speed_ratio: {value: 1.3, unit: "1", meaning: "HP/LP speed ratio (co-rotating)"}

discs:
  FAN:
    rotor: LP
    x: {value: 0.10, unit: m, meaning: "fan disc centre"}
    mass: {value: 12.0, unit: kg, meaning: "fan mass"}
    diametral_inertia: {value: 0.15, unit: "kg*m^2", meaning: "fan diametral inertia"}
    polar_inertia: {value: 0.22, unit: "kg*m^2", meaning: "fan polar inertia"}
  LPC:
    rotor: LP
    x: {value: 0.40, unit: m, meaning: "LP compressor (booster) drum centre"}
    mass: {value: 5.0, unit: kg, meaning: "LP compressor mass"}
    diametral_inertia: {value: 0.03, unit: "kg*m^2", meaning: "LP compressor diametral inertia"}
    polar_inertia: {value: 0.04, unit: "kg*m^2", meaning: "LP compressor polar inertia"}
  LPT:
    rotor: LP
    x: {value: 0.95, unit: m, meaning: "LP turbine disc centre"}
    mass: {value: 10.0, unit: kg, meaning: "LP turbine mass"}
    diametral_inertia: {value: 0.08, unit: "kg*m^2", meaning: "LP turbine diametral inertia"}
    polar_inertia: {value: 0.09, unit: "kg*m^2", meaning: "LP turbine polar inertia"}
  HPC:
    rotor: HP
    x: {value: 0.55, unit: m, meaning: "HP compressor drum centre"}
    mass: {value: 10.0, unit: kg, meaning: "HP compressor mass"}
    diametral_inertia: {value: 0.09, unit: "kg*m^2", meaning: "HP compressor diametral inertia"}
    polar_inertia: {value: 0.065, unit: "kg*m^2", meaning: "HP compressor polar inertia"}
  HPT:
    rotor: HP
    x: {value: 0.80, unit: m, meaning: "HP turbine disc centre"}
    mass: {value: 6.0, unit: kg, meaning: "HP turbine mass"}
    diametral_inertia: {value: 0.03, unit: "kg*m^2", meaning: "HP turbine diametral inertia"}
    polar_inertia: {value: 0.05, unit: "kg*m^2", meaning: "HP turbine polar inertia"}

supports:
  B1:
    disc: FAN
    x: {value: 0.05, unit: m, meaning: "fan front support plane"}
    ky: {value: 2.0e8, unit: N/m, meaning: "B1 stiffness in y"}
    kz: {value: 2.0e8, unit: N/m, meaning: "B1 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B1 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B1 damping in z"}
  B2:
    disc: LPC
    x: {value: 0.35, unit: m, meaning: "LP compressor support plane"}
    ky: {value: 5.0e5, unit: N/m, meaning: "B2 stiffness in y (squirrel cage)"}
    kz: {value: 5.0e5, unit: N/m, meaning: "B2 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B2 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B2 damping in z"}
  B3:
    disc: HPC
    x: {value: 0.50, unit: m, meaning: "HP front support plane"}
    ky: {value: 1.4e6, unit: N/m, meaning: "B3 stiffness in y (squirrel cage)"}
    kz: {value: 1.4e6, unit: N/m, meaning: "B3 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B3 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B3 damping in z"}
  B5:
    disc: LPT
    x: {value: 1.25, unit: m, meaning: "LP turbine rear support plane"}
    ky: {value: 4.2e5, unit: N/m, meaning: "B5 stiffness in y (squirrel cage)"}
    kz: {value: 4.2e5, unit: N/m, meaning: "B5 stiffness in z"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "B5 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "B5 damping in z"}

inter_shaft_bearing:
  IB1:
    lp_disc: LPC
    hp_disc: HPC
    x: {value: 0.45, unit: m, meaning: "front inter-shaft bearing plane"}
    ky: {value: 2.0e6, unit: N/m, meaning: "IB1 radial stiffness in y"}
    kz: {value: 2.0e6, unit: N/m, meaning: "IB1 radial stiffness in z"}
    k_theta: {value: 2.0e4, unit: "N*m/rad", meaning: "IB1 angular stiffness"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "IB1 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "IB1 damping in z"}
  IB2:
    lp_disc: LPT
    hp_disc: HPT
    x: {value: 0.85, unit: m, meaning: "rear inter-shaft bearing plane"}
    ky: {value: 3.0e6, unit: N/m, meaning: "IB2 radial stiffness in y"}
    kz: {value: 3.0e6, unit: N/m, meaning: "IB2 radial stiffness in z"}
    k_theta: {value: 2.0e4, unit: "N*m/rad", meaning: "IB2 angular stiffness"}
    cy: {value: 200.0, unit: "N*s/m", meaning: "IB2 damping in y"}
    cz: {value: 200.0, unit: "N*s/m", meaning: "IB2 damping in z"}

connectors:
  shaft_fan:
    end1:
      disc: FAN
      x: {value: 0.20, unit: m, meaning: "fan shaft end on the fan body"}
    end2:
      disc: LPC
      x: {value: 0.30, unit: m, meaning: "fan shaft end on the LP compressor body"}
    EI: {value: 1.5e4, unit: "N*m^2", meaning: "fan shaft bending stiffness (solid steel, 35 mm)"}
  shaft_lpt:
    end1:
      disc: LPC
      x: {value: 0.50, unit: m, meaning: "LPT shaft end on the LP compressor body"}
    end2:
      disc: LPT
      x: {value: 0.80, unit: m, meaning: "LPT shaft end on the LP turbine body"}
    EI: {value: 8.0e3, unit: "N*m^2", meaning: "LPT shaft bending stiffness (solid steel, 30 mm)"}
  hp_shaft:
    end1: {disc: HPC}
    end2: {disc: HPT}
    EI: {value: 2.9e5, unit: "N*m^2", meaning: "HP shaft bending stiffness (beam HPC-HPT)"}

unbalance:
  - disc: LPT
    amount: {value: 1.0e-4, unit: "kg*m", meaning: "LP turbine unbalance (10 g at 10 mm)"}
    phase: {value: 0.0, unit: deg, meaning: "LP turbine heavy-spot angle"}
  - disc: HPT
    amount: {value: 5.0e-5, unit: "kg*m", meaning: "HP turbine unbalance (5 g at 10 mm)"}
    phase: {value: 90.0, unit: deg, meaning: "HP turbine heavy-spot angle"}

probes:
  - {name: FAN, disc: FAN, offset: {value: 0.0, unit: m, meaning: "probe plane at the fan"}}
  - {name: LPC, disc: LPC, offset: {value: 0.0, unit: m, meaning: "probe plane at the LP compressor"}}
  - {name: LPT, disc: LPT, offset: {value: 0.0, unit: m, meaning: "probe plane at the LP turbine"}}
  - {name: HPT, disc: HPT, offset: {value: 0.0, unit: m, meaning: "probe plane at the HP turbine"}}

# Beam FE model of the same rotor (`--model fe`, rig validate): the rigid bodies
# become near-rigid light hubs, the connectors steel tubes (wall ratio 0.9) whose
# outer diameters fe_fit.fit_sections fitted to the lumped statics (rig validate:
# first three coupled modes within 3.2 %, MAC >= 0.95). The sections cover every
# plane of their rotor (discs, supports, both inter-shaft bearings, connector ends).
fe:
  mesh:
    lp_nodes: {value: 30, unit: "1", meaning: "FE nodes on the LP rotor"}
    hp_nodes: {value: 12, unit: "1", meaning: "FE nodes on the HP rotor"}
  reduction_modes: {value: 12, unit: "1", meaning: "standstill modes per plane kept in the solver basis"}
  lpt_shaft: equivalent_bearings
  shaft_mass: from_discs
  materials:
    steel:
      E: {value: 2.06e11, unit: Pa, meaning: "Young's modulus of the shaft steel"}
      nu: {value: 0.3, unit: "1", meaning: "Poisson's ratio"}
      density: {value: 7850.0, unit: "kg/m^3", meaning: "density of the shaft steel"}
    rigid_link:
      E: {value: 2.06e12, unit: Pa, meaning: "modulus of the near-rigid hubs (10 x steel)"}
      nu: {value: 0.3, unit: "1", meaning: "Poisson's ratio of the hubs"}
      density: {value: 7.85, unit: "kg/m^3", meaning: "density of the hubs (their mass is in the discs)"}
  lp_sections:
    - name: fan_hub
      mass_from: [FAN]
      material: rigid_link
      x_start: {value: 0.05, unit: m, meaning: "fan hub from B1"}
      x_end: {value: 0.20, unit: m, meaning: "fan hub to the fan shaft"}
      outer_diameter: {value: 0.15, unit: m, meaning: "fan hub diameter"}
      inner_diameter: {value: 0.0, unit: m, meaning: "solid"}
    - name: shaft_fan
      mass_from: [FAN, LPC]
      material: steel
      x_start: {value: 0.20, unit: m, meaning: "fan shaft from the fan hub"}
      x_end: {value: 0.30, unit: m, meaning: "fan shaft to the LP compressor hub"}
      outer_diameter: {value: 0.0507242, unit: m, meaning: "fan shaft tube outer diameter (fitted by fe_fit.fit_sections)"}
      inner_diameter: {value: 0.0456518, unit: m, meaning: "0.9 x outer (a tube; the fit keeps the ratio)"}
    - name: lpc_hub
      mass_from: [LPC]
      material: rigid_link
      x_start: {value: 0.30, unit: m, meaning: "LP compressor hub from the fan shaft"}
      x_end: {value: 0.50, unit: m, meaning: "LP compressor hub to the LPT shaft"}
      outer_diameter: {value: 0.15, unit: m, meaning: "LP compressor hub diameter"}
      inner_diameter: {value: 0.0, unit: m, meaning: "solid"}
    - name: shaft_lpt
      mass_from: [LPC, LPT]
      material: steel
      x_start: {value: 0.50, unit: m, meaning: "LPT shaft from the LP compressor hub"}
      x_end: {value: 0.80, unit: m, meaning: "LPT shaft to the LP turbine hub"}
      outer_diameter: {value: 0.0398075, unit: m, meaning: "LPT shaft tube outer diameter (fitted by fe_fit.fit_sections)"}
      inner_diameter: {value: 0.0358268, unit: m, meaning: "0.9 x outer (a tube; the fit keeps the ratio)"}
    - name: lpt_hub
      mass_from: [LPT]
      material: rigid_link
      x_start: {value: 0.80, unit: m, meaning: "LP turbine hub from the LPT shaft"}
      x_end: {value: 1.25, unit: m, meaning: "LP turbine hub to B5"}
      outer_diameter: {value: 0.15, unit: m, meaning: "LP turbine hub diameter"}
      inner_diameter: {value: 0.0, unit: m, meaning: "solid"}
  hp_sections:
    - name: hpc_hub
      mass_from: [HPC]
      material: rigid_link
      x_start: {value: 0.45, unit: m, meaning: "HP compressor hub from IB1"}
      x_end: {value: 0.55, unit: m, meaning: "HP compressor hub to its centre"}
      outer_diameter: {value: 0.15, unit: m, meaning: "HP compressor hub diameter"}
      inner_diameter: {value: 0.0, unit: m, meaning: "solid"}
    - name: hp_shaft
      mass_from: [HPC, HPT]
      material: steel
      x_start: {value: 0.55, unit: m, meaning: "HP shaft from the HP compressor"}
      x_end: {value: 0.80, unit: m, meaning: "HP shaft to the HP turbine"}
      outer_diameter: {value: 0.103608, unit: m, meaning: "HP shaft tube outer diameter (fitted by fe_fit.fit_sections)"}
      inner_diameter: {value: 0.0932475, unit: m, meaning: "0.9 x outer (a tube; the fit keeps the ratio)"}
    - name: hpt_hub
      mass_from: [HPT]
      material: rigid_link
      x_start: {value: 0.80, unit: m, meaning: "HP turbine hub from its centre"}
      x_end: {value: 0.85, unit: m, meaning: "HP turbine hub to IB2"}
      outer_diameter: {value: 0.15, unit: m, meaning: "HP turbine hub diameter"}
      inner_diameter: {value: 0.0, unit: m, meaning: "solid"}
