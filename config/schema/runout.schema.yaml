$schema: "https://json-schema.org/draft/2020-12/schema"
$id: runout.schema.yaml
title: runout block of a scene (shallow-water SPH with entrainment)
description: >
  Options of `dfpipe runout`. Every key is optional; a scene with only terrain and
  release runs with these defaults. Units are SI. See docs/runout.md.
type: object
additionalProperties: false
default: {}
properties:
  density:
    type: number
    exclusiveMinimum: 0
    default: 2000.0
    description: Bulk density of the flowing debris (kg m-3).
  gravity:
    type: number
    exclusiveMinimum: 0
    default: 9.81
    description: Gravitational acceleration (m s-2).
  friction:
    type: object
    additionalProperties: false
    default: {}
    description: Basal resistance.
    properties:
      model:
        enum: [manning_coulomb, voellmy, bingham, pouliquen_forterre]
        default: manning_coulomb
        description: >
          manning_coulomb: Coulomb rho g_n h tan(delta) plus Manning rho g_n n^2 u^2 / h^(1/3)
          (eqs. 5-7 of Dolojan, Tsuji, Nomura, Terada & Moriguchi 2026, shallow-water SPH with erosion and entrainment); voellmy: mu rho g_n h + rho g u^2 / xi;
          bingham: depth-averaged Bingham, tau_b from the plug-flow law chosen by
          bingham_law; pouliquen_forterre: granular friction rho g_n h mu(h, Fr) of Pouliquen &
          Forterre (2002), Fr = u / sqrt(g_n h), keys pf_* or granular_from. The laws, their keys and what they become in the solver are one
          table, dfpipe.runout.laws (docs/runout.md, "Basal resistance").
      friction_angle_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 8.0
        description: Basal Coulomb friction angle delta (degrees), manning_coulomb.
      manning_n:
        type: number
        minimum: 0
        default: 0.03
        description: Manning coefficient n (s m-1/3), manning_coulomb; 0 for pure Coulomb.
      pore_pressure_ratio:
        type: number
        minimum: 0
        exclusiveMaximum: 1
        default: 0.0
        description: >
          Basal pore-fluid pressure over the total basal normal stress, lambda (-), of the
          flow: the Coulomb part of manning_coulomb and voellmy becomes
          rho g_n h (1 - lambda) tan(delta) (resp. mu (1 - lambda)), effective-stress
          friction as in Iverson (1997) and D-Claw. A constant lambda is the same as the
          friction angle atan((1 - lambda) tan(delta)); it lets a measured lambda (USGS
          flume: pbed / sigma, docs/runout.md) be given beside a grain friction angle.
          Not used by bingham.
      voellmy_mu:
        type: number
        minimum: 0
        default: 0.15
        description: Voellmy dry-friction coefficient mu (-).
      voellmy_xi:
        type: number
        exclusiveMinimum: 0
        default: 500.0
        description: Voellmy turbulence coefficient xi (m s-2).
      tau_y_pa:
        type: number
        minimum: 0
        default: 500.0
        description: Bingham yield stress tau_y (Pa); ignored when bingham_from is given.
      eta_b_pa_s:
        type: number
        minimum: 0
        default: 50.0
        description: Bingham plastic viscosity eta_B (Pa s); ignored when bingham_from is given.
      bingham_law:
        enum: [approximate, exact]
        default: approximate
        description: >
          Basal stress of the bingham model. approximate: tau_b = 1.5 tau_y + 3 eta_B u / h
          (linear in u; 6 % high at tau_y/tau_b = 1/2, and its yield is 1.5 tau_y, so a layer
          stops at 1.5 times the true stopping thickness); exact: the root tau_b >= tau_y of
          the plug-flow cubic 2 tau_b^3 - 3 (tau_y + 2 eta_B u / h) tau_b^2 + tau_y^3 = 0
          (tau_b -> tau_y as u -> 0, so a layer stops at h = tau_y / (rho g sin theta)).
      bingham_from:
        type: string
        description: >
          The rheology stage's summary.yaml (e.g. results/<study>/rheology/summary.yaml); tau_y and
          eta_B are read from its top-level tau_y_pa and eta_b_pa_s mappings.
      bingham_statistic:
        enum: [median, mean, p05, p95]
        default: median
        description: Which statistic of summary.yaml to use.
      pf_mu1:
        type: number
        minimum: 0
        default: 0.3839
        description: >
          pouliquen_forterre: mu1 = tan(theta_1) (-), the dynamic friction of thick layers
          (h_stop -> infinity); default tan 21 deg (glass beads, Pouliquen & Forterre 2002, as
          recalled). Ignored when granular_from is given.
      pf_mu2:
        type: number
        minimum: 0
        default: 0.5938
        description: >
          pouliquen_forterre: mu2 = tan(theta_2) (-), the friction of thin layers (h_stop -> 0);
          above mu1. Default tan 30.7 deg. Ignored when granular_from is given.
      pf_mu3:
        type: number
        minimum: 0
        default: 0.4081
        description: >
          pouliquen_forterre: mu3 = tan(theta_3) (-), the start friction of thick layers:
          mu_start(h) = mu3 + (mu2 - mu1) / (h / L + 1) holds a layer at rest; at least mu1
          (mu1 itself: no start/stop hysteresis). Default tan 22.2 deg. Ignored when granular_from is given.
      pf_beta:
        type: number
        exclusiveMinimum: 0
        default: 0.136
        description: >
          pouliquen_forterre: beta (-) of the flow rule Fr = beta h / h_stop(theta) - Gamma.
          Ignored when granular_from is given.
      pf_length_m:
        type: number
        exclusiveMinimum: 0
        default: 0.00065
        description: >
          pouliquen_forterre: L (m), the h_stop length: tan(theta) = mu1 + (mu2 - mu1) /
          (h_stop / L + 1) (L d in the granular stage's file, d the grain diameter). Default
          0.65 mm (0.5 mm glass beads). Ignored when granular_from is given.
      pf_froude_offset:
        type: number
        default: 0.0
        description: >
          pouliquen_forterre: Gamma (-), offset of the flow rule (Forterre & Pouliquen 2003);
          0 is Pouliquen (1999). Ignored when granular_from is given.
      pf_exponent:
        type: number
        exclusiveMinimum: 0
        default: 0.001
        description: >
          pouliquen_forterre: gamma (-) of the blend mu = (Fr/beta)^gamma (mu(h, beta) -
          mu_start(h)) + mu_start(h) below Fr = beta (Pouliquen & Forterre 2002: 1e-3, a
          near-jump from start to dynamic friction). Ignored when granular_from is given.
      granular_from:
        type: string
        description: >
          The granular stage's friction-law parameter file (YAML, format
          dfpipe-granular-friction, docs/granular.md); pf_mu1, pf_mu2, pf_mu3, pf_beta,
          pf_length_m, pf_froude_offset and pf_exponent are read from the value entries of its
          pouliquen_forterre mapping (mu1, mu2, mu3, beta, length, froude_offset, exponent).
  earth_pressure:
    type: object
    additionalProperties: false
    default: {}
    description: Lateral earth-pressure coefficient k in the pressure term.
    properties:
      model:
        enum: [fixed, rankine]
        default: fixed
        description: >
          fixed: k everywhere (1 = hydrostatic); rankine: k_a = (1 - sin phi)/(1 + sin phi)
          where the flow expands, k_p = 1/k_a where it compresses (eqs. 3-4).
      k:
        type: number
        exclusiveMinimum: 0
        default: 1.0
        description: The fixed coefficient (-).
      internal_friction_angle_deg:
        type: number
        minimum: 0
        maximum: 89
        default: 30.0
        description: Internal friction angle phi for rankine (degrees).
  particles:
    type: object
    additionalProperties: false
    default: {}
    properties:
      spacing:
        type: number
        exclusiveMinimum: 0
        description: >
          Initial particle spacing (m, horizontal). Default: the terrain cell size, or finer
          so that the release gets about target_count particles.
      target_count:
        type: integer
        minimum: 1
        default: 3000
        description: Particle count the default spacing aims at (ignored when spacing is given).
      smoothing_factor:
        type: number
        minimum: 0.8
        maximum: 3.0
        default: 1.3
        description: >
          Smoothing length ell = factor * sqrt(V / d) (kernel support 2 ell), V the particle's
          own volume or the local mean volume (smoothing_length_from).
      smoothing_length_from:
        enum: [number_density, own_volume]
        default: number_density
        description: >
          number_density: ell = factor / sqrt(n_i), n_i = sum_j x_ij W(r_ij, ell_i) the particles
          per unit area, each neighbour counted with x_ij = min(1, 2 V_j / V_i); so ell follows
          the local spacing (factor sqrt(Vbar / d), Vbar the local mean volume) and split
          daughters of different volume get kernels sized to it. own_volume: ell = factor
          sqrt(V_i / d_i) (Vacondio et al. 2012), which gives a half-volume daughter 0.71 times
          its neighbours' ell (its depth came out 10-15 % low). AvaFrame's 22/21 deg dam break,
          spacing 1 / 0.75 / 0.5 m: thickness L2 1.08 / 1.16 / 1.03 % against 1.53 / 1.81 /
          1.56 % with own_volume; still lake: largest spurious speed 2.7 % of the wave speed
          against 4.3 %.
      max_smoothing_ratio:
        type: number
        minimum: 1
        default: 2.0
        description: Cap of ell as a multiple of the initial ell (keeps thin films from widening the cell list).
      min_smoothing_ratio:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.5
        description: >
          Floor of ell as a multiple of the initial ell. A particle squeezed between close
          neighbours can otherwise find a self-consistent tiny ell with a huge depth (its own
          kernel peak), whose pressure then throws it out at the speed limit (seen with
          splitting on an entraining bed); below the floor ell stops following the depth.
      split_volume_ratio:
        type: number
        minimum: 1.5
        default: 2.0
        description: A particle whose volume grows (by entrainment) past this multiple of its initial volume splits into 4.
      split_area_ratio:
        type: number
        minimum: 0
        default: 0.0
        description: Also split where a particle's area V/d exceeds this multiple of spacing^2 (0 = off).
      split_stretch_ratio:
        type: number
        minimum: 0
        default: 1.05
        description: >
          Split a particle in 2 along its stretch direction once its Lagrangian area exceeds
          this multiple (0 = off, else above 1) of its cross-stretch spacing squared; 0 also turns
          off split_ahead_ratio. The daughters take the
          local linear velocity u +- S e. Keeps a one-directional stretch (dam-break front)
          resolved and, on an entraining bed, the particle spacing as the volume grows (USGS
          flume: 800 -> 10,801 particles; 1,810 without splitting, which under-resolves the
          entrainment: 8.857 m3 eroded instead of 10.769 m3). AvaFrame's 22/21 deg dam break at
          1 m (min_split_volume_ratio 0.015): momentum L2 error 2.33 % and 1 %-front error -1.5 %
          with 1.05, 3.06 % and -5.4 % with 1.2.
      split_ahead_ratio:
        type: number
        minimum: 0
        default: 1.05
        description: >
          Also split a particle in 2 (along its stretch direction, or its path where it has no
          neighbours) once the area per particle its smoothing length says (ell^2 /
          smoothing_factor^2) exceeds this multiple of its Lagrangian area, of its value when
          the particle was created and of its cross-stretch spacing squared (0 = off, else
          above 1). Catches
          front particles that outrun their neighbours: their div u, and so their Lagrangian
          area, stop growing, but their smoothing length does not. A resting release's edges
          and corners keep their starting value and stay whole. AvaFrame's 22/21 deg dam break
          at 1 m (min_split_volume_ratio 0.015): momentum L2 error 2.33 % and 1 %-front error
          -1.5 % with 1.05; 4.06 % and -13.1 % with 0.
      min_split_volume_ratio:
        type: number
        minimum: 0
        default: 0.0625
        description: >
          No split makes particles smaller than this fraction of the initial mean particle
          volume (0.0625: daughters down to 1/8 of it). A thin front holds little volume
          (thickness ~ distance behind the front squared), so sharp fronts need lighter
          particles: AvaFrame's dam break at 1 m gives a 1 %-front error of -5.4 % with 0.0625
          and -1.5 % with 0.015 (1/32); the USGS flume then took 139.3 s instead of 59.8 s.
      max_particles:
        type: integer
        minimum: 1
        default: 1000000
        description: Splitting stops at this many particles.
  time:
    type: object
    additionalProperties: false
    default: {}
    properties:
      end_time:
        type: number
        exclusiveMinimum: 0
        default: 120.0
        description: Simulated time at which the run ends at the latest (s).
      output_interval:
        type: number
        exclusiveMinimum: 0
        default: 5.0
        description: Interval of the gridded snapshots and time series (s).
      cfl:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 0.3
        description: Courant number; dt = cfl * min(ell / (c + |u|)).
      max_dt:
        type: number
        exclusiveMinimum: 0
        default: 0.5
        description: Largest time step (s).
      max_steps:
        type: integer
        minimum: 1
        default: 500000
        description: The run stops with an error after this many steps.
  stop_at_rest:
    type: object
    additionalProperties: false
    default: {}
    description: Stop before end_time once the flow has (nearly) come to rest.
    properties:
      enabled: {type: boolean, default: true, description: "stop at rest"}
      kinetic_energy_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.01
        description: Stop when the kinetic energy falls below this fraction of its peak (AvaFrame's criterion).
      min_time:
        type: number
        minimum: 0
        default: 1.0
        description: Never stop before this simulated time (s).
  entrainment:
    type: object
    additionalProperties: false
    default: {}
    description: Rate options; the bed strength is the scene's erodible_bed block.
    properties:
      basal_velocity_factor:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        default: 1.0
        description: u_b = factor * |u| in the rate's denominator (eq. 8).
      min_speed:
        type: number
        exclusiveMinimum: 0
        default: 0.1
        description: No entrainment below this speed (m s-1); guards u_b -> 0.
  pore_pressure:
    type: object
    additionalProperties: false
    default: {}
    description: >
      Basal pore-pressure ratio lambda = p_b / (rho g_n h) of the flow (docs/runout.md, "Evolving
      pore pressure"). constant (the default): lambda is friction.pore_pressure_ratio everywhere
      and always. evolving: each particle carries its own lambda, starting at initial_ratio and
      following d(lambda)/dt = -(pi^2 D / (4 h^2)) (lambda - rho_f / rho) - c (1 - lambda) |u| / h
      (relaxation of the excess pore pressure at the leading-mode rate of 1-D consolidation of a
      layer drained at its top, and a simplified Iverson and George 2014 dilatancy source), integrated
      exactly over each step and kept in [0, 1]; the Coulomb part of manning_coulomb and voellmy
      acts on (1 - lambda). Entrained bed material joins with the bed's ratio, volume- (= mass-)
      weighted.
    properties:
      model:
        enum: [constant, evolving]
        default: constant
        description: >
          constant: friction.pore_pressure_ratio, the same for all particles at all times;
          evolving: a ratio per particle that relaxes, dilates and mixes (manning_coulomb and
          voellmy only).
      initial_ratio:
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
        description: >
          lambda_0 (-), the ratio of the released material at t = 0 (evolving); 1 = liquefied
          (no effective stress), rho_f / rho = hydrostatic.
      hydraulic_diffusivity:
        type: number
        exclusiveMinimum: 0
        default: 0.001
        description: >
          D (m2 s-1), hydraulic diffusivity k / (alpha mu) of the debris (permeability k,
          compressibility alpha, fluid viscosity mu); the excess ratio relaxes at the rate
          pi^2 D / (4 h^2) (evolving); a 0.2 m layer loses half its excess in
          0.0112 / D seconds (D in m2 s-1). The USGS flume fit is in docs/runout.md.
      fluid_density:
        type: number
        exclusiveMinimum: 0
        default: 1000.0
        description: >
          Pore-fluid density rho_f (kg m-3); the hydrostatic ratio the relaxation tends to is
          rho_f / runout.density (evolving; must not exceed runout.density).
      dilatancy_coefficient:
        type: number
        default: 0.0
        description: >
          c (-) of the shear source -c (1 - lambda) |u| / h (evolving): > 0 dilative (dense)
          material, pore pressure falls while it shears; < 0 contractive (loose), it rises
          towards liquefaction; 0 none. D-Claw's source -3 |u| tan(psi) / (alpha h) with
          alpha = a / (m sigma_e) is this with c = 3 m tan(psi) / a and tan(psi) held constant.
      entrained_ratio:
        type: number
        minimum: 0
        maximum: 1
        description: >
          lambda of entrained bed material as it joins a particle (evolving; needs the scene's
          erodible_bed); without it, erodible_bed.pore_pressure_ratio.
  depth_iterations:
    type: integer
    minimum: 1
    maximum: 20
    default: 3
    description: Most Newton steps per particle and time step on the depth / smoothing-length equation.
  depth_tolerance:
    type: number
    exclusiveMinimum: 0
    default: 1.0e-3
    description: A particle's depth iteration stops once its own |R|/d (|R|/n with number_density) is below this (-).
  viscosity_alpha:
    type: number
    minimum: 0
    default: 1.0
    description: Monaghan artificial-viscosity coefficient alpha (-), acting between approaching particles.
  curvature:
    type: boolean
    default: true
    description: Add the centripetal term u^T H u cos(theta) of the bed curvature to the normal gravity.
  min_thickness:
    type: number
    exclusiveMinimum: 0
    default: 1.0e-4
    description: Thickness floor in the resistance terms (m); avoids division by zero in thin films.
  max_speed:
    type: number
    exclusiveMinimum: 0
    default: 150.0
    description: A particle faster than this (m s-1) stops the run with a SolverError (blow-up guard).
  arrival_threshold:
    type: number
    exclusiveMinimum: 0
    default: 0.01
    description: Thickness (m) that counts as arrival in the arrival_time map.
  progress_interval:
    type: number
    exclusiveMinimum: 0
    default: 10.0
    description: Wall-clock seconds between progress lines in the log.
