$schema: "https://json-schema.org/draft/2020-12/schema"
$id: granular.schema.yaml
title: granular block of the study config
description: >
  DEM chute runs of steady granular flow down an incline (docs/granular-chute.md), one per
  (base, slope); Kano's micropolar model solved for each with the run's energy ratio T
  (docs/granular.md); mu(I) and Pouliquen's flow rule fitted from the runs and written as the
  friction-law parameter file the runout reads through runout.friction.granular_from. A chute is
  not tied to a scene's terrain: the block belongs to the study. Optional: without it the workflow
  runs no granular job. Defaults are the set-up of Yokota, Iwai & Naito (2026) in a 0.1 m x 0.1 m
  periodic cell (408 flowing spheres).
type: object
additionalProperties: false
properties:
  slopes_deg:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: number, exclusiveMinimum: 0, maximum: 60}
    default: [26, 27, 28]
    description: >-
      Slope angles theta of the runs (degrees, in (0, 60]). Below the angle of repose (spheres of the
      default set-up: rough base 25 deg) the layer stops: the run says so and its file carries
      flowing = 0. Above 60 deg no steady layer exists (it accelerates along the slope); refused
  bases:
    type: array
    minItems: 1
    uniqueItems: true
    items: {enum: [rough, smooth]}
    default: [rough]
    description: >-
      Bases of the runs: rough (a layer of fixed spheres like the flowing ones) and/or smooth (the flat
      wall with wall_friction)
  layer_thickness_m:
    type: number
    exclusiveMinimum: 0
    default: 0.30
    description: Thickness h of the static layer before the tilt (m); with bulk_density_kg_m3 it sets the particle count
  bulk_density_kg_m3:
    type: number
    exclusiveMinimum: 0
    default: 1515.0
    description: Bulk density of the static layer that sets the particle count (kg m-3; the abstract's 1515)
  particle_radius_m:
    type: number
    exclusiveMinimum: 0
    default: 0.010
    description: Mean particle radius a (m)
  radius_spread:
    type: number
    minimum: 0
    exclusiveMaximum: 0.5
    default: 0.05
    description: Radii uniform in a (1 +- spread) (-); keeps the thin cell from crystallising
  particle_density_kg_m3:
    type: number
    exclusiveMinimum: 0
    default: 2650.0
    description: Particle material density rho_p (kg m-3)
  restitution:
    type: number
    exclusiveMinimum: 0
    maximum: 1
    default: 0.10
    description: >-
      Coefficient of restitution e of the normal and tangential dashpots (-), in (0, 1]; e = 1 is
      undamped (the micropolar collisional term then vanishes)
  friction:
    type: number
    exclusiveMinimum: 0
    default: 1.00
    description: >-
      Particle-particle Coulomb friction coefficient mu (-), > 0 (mu = 0: frictionless spheres do not
      spin and have no steady flow on a slope; refused)
  wall_friction:
    type: number
    minimum: 0
    default: 1.00
    description: Friction coefficient between particles and the smooth base wall (-)
  rolling_friction:
    type: number
    minimum: 0
    default: 0.05
    description: >-
      Type-C rolling-resistance coefficient mu_r between particles and at the wall (-); stands for the
      polyhedra's shape resistance (assumed, not fitted)
  stiffness_n_m:
    type: number
    exclusiveMinimum: 0
    default: 50000.0
    description: Normal contact stiffness k_n (N m-1); k_t = 2/7 k_n; the time step is t_c / 50
  domain:
    type: object
    additionalProperties: false
    default: {}
    description: The periodic cell
    properties:
      length_m: {type: number, exclusiveMinimum: 0, default: 0.10, description: "Cell length along the slope x (m)"}
      width_m: {type: number, exclusiveMinimum: 0, default: 0.10, description: "Cell width across the slope z (m)"}
  settle_time_s:
    type: number
    exclusiveMinimum: 0
    default: 0.6
    description: Settling time under gravity normal to the base before the tilt (s)
  flow_time_s:
    type: number
    exclusiveMinimum: 0
    default: 16.0
    description: Simulated flow time after the tilt (s)
  average_time_s:
    type: number
    exclusiveMinimum: 0
    default: 4.0
    description: Averaging window at the end of the flow (s), at most flow_time_s
  sample_interval_s:
    type: number
    exclusiveMinimum: 0
    default: 0.01
    description: Interval between the samples of the averaging window (s)
  coarse_graining_width_m:
    type: number
    exclusiveMinimum: 0
    default: 0.005
    description: Standard deviation w of the Gaussian coarse-graining kernel in y (m; a / 2)
  grid_step_m:
    type: number
    exclusiveMinimum: 0
    default: 0.0025
    description: Spacing of the profile grid in y (m)
  steady_tolerance:
    type: number
    exclusiveMinimum: 0
    default: 0.05
    description: >-
      A run is steady when its flowing kinetic energy changes by less than this fraction over the
      averaging window (-)
  stopped_speed_m_s:
    type: number
    exclusiveMinimum: 0
    default: 0.01
    description: A run has stopped when the mean speed of the layer over the averaging window is below this (m s-1)
  seed:
    type: integer
    minimum: 0
    default: 0
    description: Seed of the random base, the radii and the initial jitter
  micropolar:
    type: object
    additionalProperties: false
    default: {}
    description: Kano's micropolar model solved for each flowing run (dfpipe.granular.micropolar)
    properties:
      t_quantile:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.96
        description: Quantile of the run's per-particle T = E_k / E_r distribution used as the model's T (-; Yokota et al. 0.96)
      nu_max:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.64
        description: Maximum solid fraction in the mean neighbour distance r = 2a (nu_max / nu)^(1/3) (-)
      zeta_deg:
        type: number
        exclusiveMinimum: 0
        maximum: 90
        default: 90.0
        description: Angle zeta of the collisional term's 1 / sin(zeta) (degrees)
      slip_length:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: Navier slip length l_s of the smooth base in particle diameters (-)
  fit:
    type: object
    additionalProperties: false
    default: {}
    description: The fits written to the friction-law parameter file
    properties:
      confidence:
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.95
        description: Confidence level of the intervals (-)
      beta:
        type: number
        exclusiveMinimum: 0
        default: 0.136
        description: >-
          Flow-rule slope beta used when the runs carry no stopping bracket (no stopped slope below a
          flowing one at one thickness) to split the fitted beta / L (-; Pouliquen & Forterre 2002)
      i0_fallback:
        type: number
        exclusiveMinimum: 0
        default: 0.279
        description: >-
          I_0 of mu(I) (-) used when the runs do not identify all three parameters (a narrow range of I:
          few slopes); then only mu_s and mu_2 are fitted (default: glass beads, Jop, Forterre & Pouliquen
          2006, given, not fitted)
      exclude_diameters:
        type: number
        minimum: 0
        default: 2.0
        description: Profile points within this many diameters of the base top and of the flow top are left out of the mu(I) fit (-)
