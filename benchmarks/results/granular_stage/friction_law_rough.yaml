format: dfpipe-granular-friction
version: 1
pouliquen_forterre:
  mu1:
    value: 0.44492520707782834
    units: '-'
    meaning: 'tan(theta_1): friction of thick layers (h_stop -> infinity)'
  mu2:
    value: 0.625410674829664
    units: '-'
    meaning: 'tan(theta_2): friction of thin layers (h_stop -> 0)'
  mu3:
    value: 0.44492520707782834
    units: '-'
    meaning: 'tan(theta_3): start (static) friction of thick layers'
  beta:
    value: 0.19465326320737772
    units: '-'
    meaning: slope of the flow rule Fr = beta h / h_stop - Gamma, Fr = u / sqrt(g
      h cos theta)
  L:
    value: 3.158539159431694
    units: '-'
    meaning: 'h_stop length scale in grain diameters: tan theta = mu1 + (mu2 - mu1)
      / (1 + h_stop / (L d))'
  d:
    value: 0.02
    units: m
    meaning: grain diameter
  length:
    value: 0.06317078318863388
    units: m
    meaning: L d, the length scale the runout uses
  froude_offset:
    value: 0.0
    units: '-'
    meaning: Gamma of Forterre & Pouliquen (2003), 0 for Pouliquen (1999)
  exponent:
    value: 0.001
    units: '-'
    meaning: gamma of the blend mu = (Fr/beta)^gamma (mu_dyn(h, beta) - mu_start(h))
      + mu_start(h), Fr < beta
mu_of_i:
  mu_s:
    value: 0.44492520707782834
    units: '-'
    meaning: mu(I) at I -> 0
    stderr: 0.004262273696215767
    interval:
    - 0.43653605006936336
    - 0.45331436408629333
    confidence: 0.95
  mu_2:
    value: 0.625410674829664
    units: '-'
    meaning: mu(I) at I -> infinity
    stderr: 0.00842039136010662
    interval:
    - 0.6088373643791001
    - 0.6419839852802278
    confidence: 0.95
  I_0:
    value: 0.279
    units: '-'
    meaning: inertial number of the mid-way friction (mu_s + mu_2) / 2
provenance:
  created_utc: '2026-12-25T12:52:53Z'
  software: dfpipe 0.1.0 (dfpipe.granular.laws)
  method: mu(I) least squares on the DEM profiles; flow rule from it (see note)
  confidence: 0.95
  data:
  - results/granular_real/granular/chute_rough_25.nc
  - results/granular_real/granular/chute_rough_26.nc
  - results/granular_real/granular/chute_rough_27.nc
  - results/granular_real/granular/chute_rough_28.nc
  n_points: 290
  rms_residual: 0.012070748449940895
  note: 'mu(I): the three-parameter fit is not identified by these runs (I in [0.0607,
    0.219], mu in [0.474, 0.533], 290 points): mu_s and mu_2 fitted at I_0 = 0.279
    (granular.fit.i0_fallback, given); mu1 = mu_s and mu2 = mu_2 of the mu(I) fit;
    beta / L = 0.0616276 from the Froude numbers of 3 flowing runs (rms 0.07927);
    h_stop(25.5 deg) = 0.2926 m (stopped at 25, flowing at 26 deg), beta = L (beta
    / L)'
runs:
- source: rough_25.nc
  base: rough
  slope_deg: 25.0
  flowing: false
  steady: false
- source: rough_26.nc
  base: rough
  slope_deg: 26.0
  flowing: true
  steady: false
  flow_depth_m: 0.3150742075284504
  u_surface: 1.3357918392482089
  u_depth_mean: 0.6926921364788359
  froude: 0.4155939665959828
  t96: 13.359345827874806
  t_model: 13.359345827874783
  model_u_surface: 43.666196321144575
  u_rms_error_rel: 21.22132995376836
  u_max_error_rel: 31.68937198008348
  spin_rms_error_rel: 24.06480090095465
  t_fitted: 2617.7227600898195
  u_rms_error_rel_fitted_t: 0.07549807178032629
- source: rough_27.nc
  base: rough
  slope_deg: 27.0
  flowing: true
  steady: false
  flow_depth_m: 0.3200742075284504
  u_surface: 1.8667534083503534
  u_depth_mean: 0.9925735071810126
  froude: 0.5934202935623687
  t96: 14.215022440623786
  t_model: 14.21502244062376
  model_u_surface: 45.76030559674701
  u_rms_error_rel: 15.757105747630929
  u_max_error_rel: 23.51331032371614
  spin_rms_error_rel: 12.726842854747886
  t_fitted: 1843.8929730037858
  u_rms_error_rel_fitted_t: 0.06368256535409977
- source: rough_28.nc
  base: rough
  slope_deg: 28.0
  flowing: true
  steady: false
  flow_depth_m: 0.3225742075284504
  u_surface: 2.4105254886063587
  u_depth_mean: 1.4329351164427686
  froude: 0.8572544323429991
  t96: 14.783946869947295
  t_model: 14.783946869947268
  model_u_surface: 46.907547962322134
  u_rms_error_rel: 12.333667027466177
  u_max_error_rel: 18.45946980608019
  spin_rms_error_rel: 12.405869059867554
  t_fitted: 1377.4850453184058
  u_rms_error_rel_fitted_t: 0.019558876588430137
