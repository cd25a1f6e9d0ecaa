meta:
  samples: 131072
  effective_samples: 8377
  sampler: sobol
  seed: 20240601
  slope_deg: 10.0
  inflow_volume: 0.2960000000000001
  source: joint samples of results/dfpipe_full_study_reservoir_abstract_81-point_design/rheology/parameters.nc
    (10000)
  truncated_to_box: true
  probability_inside_box: 0.8377
  allow_extrapolation: false
  chosen_models:
    overflow_volume: linear_interactions
    overflow_volume_debris: log_interactions
  surface_uncertainty: 'included: 1000 coefficient draws per response from the least-squares
    posterior (multivariate t, covariance s2 (X^T X)^-1), each evaluated on 16384
    samples per water level'
  surface_draws:
    capture_rate: 1000
    capture_rate_debris: 1000
  surface_draw_samples: 16384
  surface_draw_seed: 20240602
  cases_check:
    adjacent_pairs: 54
    higher_at_lower_level: 2
    equal: 38
    lower_at_lower_level: 14
  discretisation_error: 'from the reservoir case files: the largest estimate over
    the cases at each water level'
  warnings:
  - 'overflow_volume_debris: the chosen model''s leave-one-out Q2 is 0.641 (< 0.8):
    the surface predicts left-out cases poorly, so its capture rates are indicative
    only'
quantiles:
- 0.05
- 0.25
- 0.5
- 0.75
- 0.95
thresholds:
- 0.5
- 0.8
- 0.9
- 0.95
confidence: 0.95
rates:
  capture_rate:
    '0.11':
      mean: 0.792546269060947
      mean_ci:
      - 0.7729960511782359
      - 0.8112640260462908
      mean_sampling_ci:
      - 0.7916444236389167
      - 0.7934481144829774
      mean_surface_sd: 0.009565115727813997
      discretisation_error: 0.1678
      std: 0.04211417250705492
      quantiles:
        '0.05': 0.731484767163517
        '0.25': 0.7593120377960065
        '0.5': 0.7870391150455012
        '0.75': 0.8229260364476052
        '0.95': 0.8696429180378692
      quantile_ci:
        '0.05':
        - 0.7088488131684108
        - 0.7531496051637679
        '0.25':
        - 0.7397530849179113
        - 0.7786502576485347
        '0.5':
        - 0.7681893079831278
        - 0.8057013807562486
        '0.75':
        - 0.8014896981233912
        - 0.8440759455458143
        '0.95':
        - 0.8425033762979631
        - 0.8980851931249623
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.39629364013671875
          ci:
          - 0.2603175930722428
          - 0.551314061521742
          sampling_ci:
          - 0.3858691620185459
          - 0.40681318835323826
        '0.9':
          p: 0.0
          ci:
          - 0.0
          - 0.045352963260566335
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.95':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.18':
      mean: 0.7030414397602534
      mean_ci:
      - 0.6910570393374263
      - 0.7149085574780917
      mean_sampling_ci:
      - 0.7020186132117532
      - 0.7040642663087535
      mean_surface_sd: 0.006096683745842663
      discretisation_error: 0.1678
      std: 0.04776372164905883
      quantiles:
        '0.05': 0.6338386851727908
        '0.25': 0.6653648877492975
        '0.5': 0.6967760442047344
        '0.75': 0.7373916449408269
        '0.95': 0.790689332357487
      quantile_ci:
        '0.05':
        - 0.6195919338849788
        - 0.6485317182214828
        '0.25':
        - 0.6526778666984205
        - 0.6782915730977956
        '0.5':
        - 0.6847327988323668
        - 0.7086655914279343
        '0.75':
        - 0.7241505010087786
        - 0.7518653302556567
        '0.95':
        - 0.7733278254541692
        - 0.8092779292944956
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.0280609130859375
          ci:
          - 0.0
          - 0.07387879299125735
          sampling_ci:
          - 0.02473492658792557
          - 0.0318195374228023
        '0.9':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.95':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.25':
      mean: 0.6135366104595598
      mean_ci:
      - 0.595987707220631
      - 0.6324495819746025
      mean_sampling_ci:
      - 0.6123927877170736
      - 0.6146804332020459
      mean_surface_sd: 0.009246416174594846
      discretisation_error: 0.1678
      std: 0.05341397441050375
      quantiles:
        '0.05': 0.53619438506997
        '0.25': 0.5714391367568794
        '0.5': 0.6065007492332966
        '0.75': 0.6517750985954265
        '0.95': 0.7114873872535086
      quantile_ci:
        '0.05':
        - 0.5148686403035316
        - 0.557089587097469
        '0.25':
        - 0.5529496170421474
        - 0.5896688063920847
        '0.5':
        - 0.589131984180552
        - 0.6252498195166101
        '0.75':
        - 0.6321333360260531
        - 0.6719244063817362
        '0.95':
        - 0.6855169271320328
        - 0.7389705663420809
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9890025897918218
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.9':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.95':
          p: 0.0
          ci:
          - 0.0
          - 0.00045836194844743833
          sampling_ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
  capture_rate_debris:
    '0.11':
      mean: 0.9815799059638162
      mean_ci:
      - 0.9721184755014146
      - 0.9909346776792476
      mean_sampling_ci:
      - 0.9814172679998782
      - 0.9817425439277542
      mean_surface_sd: 0.004937279915033712
      discretisation_error: 0.1041
      std: 0.007594830668499918
      quantiles:
        '0.05': 0.9674110838038384
        '0.25': 0.9768078382658776
        '0.5': 0.9825779916515346
        '0.75': 0.9874122600346817
        '0.95': 0.9921729602468007
      quantile_ci:
        '0.05':
        - 0.9578706028096818
        - 0.976534713541666
        '0.25':
        - 0.9678273563611952
        - 0.9863921824909083
        '0.5':
        - 0.972973260888036
        - 0.992800601619544
        '0.75':
        - 0.9766633531149739
        - 0.9986829377724428
        '0.95':
        - 0.9800450080331379
        - 0.9999946704510146
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9910664195252371
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.18':
      mean: 0.9887782471162342
      mean_ci:
      - 0.9823583380010533
      - 0.9939868640107543
      mean_sampling_ci:
      - 0.9886616033142578
      - 0.9888948909182106
      mean_surface_sd: 0.0030555148187861587
      discretisation_error: 0.1041
      std: 0.005447005748781803
      quantiles:
        '0.05': 0.9785342159024184
        '0.25': 0.9854631883761031
        '0.5': 0.9895664718285986
        '0.75': 0.9929776586346248
        '0.95': 0.9961858305883607
      quantile_ci:
        '0.05':
        - 0.9723840849482122
        - 0.983949660800056
        '0.25':
        - 0.9793679443681049
        - 0.99116592391198
        '0.5':
        - 0.9830091777598186
        - 0.9954748788981157
        '0.75':
        - 0.9856201197891389
        - 0.9998510597984864
        '0.95':
        - 0.9877904934741705
        - 0.9999988056050856
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.25':
      mean: 0.995892188296333
      mean_ci:
      - 0.9857034735676297
      - 0.9995999342735175
      mean_sampling_ci:
      - 0.9958209138435214
      - 0.9959634627491445
      mean_surface_sd: 0.003885327882890811
      discretisation_error: 0.1041
      std: 0.0033283581950157167
      quantiles:
        '0.05': 0.9894092641078188
        '0.25': 0.9939449577007367
        '0.5': 0.9964528602802704
        '0.75': 0.9985791733851119
        '0.95': 1.0
      quantile_ci:
        '0.05':
        - 0.9796520751657671
        - 0.9971528821447765
        '0.25':
        - 0.9838855063787209
        - 1.0000020272769556
        '0.5':
        - 0.9860375988069853
        - 0.9999945578259368
        '0.75':
        - 0.9869672039324014
        - 0.9999790829077382
        '0.95':
        - 0.9884659053436324
        - 1.0
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 1.0
          sampling_ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.09903717041015625
finding:
  capture_rate:
    verdict: inconclusive
    pairs:
    - water_level_low: 0.11
      water_level_high: 0.18
      mean_difference: 0.08950482930069362
      sampling_ci:
      - 0.08938377696731675
      - 0.08962588163407048
      ci:
      - 0.07527653298590165
      - 0.10342142611254718
      discretisation_error: 0.3356
      combined_interval:
      - -0.26032346701409836
      - 0.4390214261125472
      exceeds_combined_uncertainty: false
      verdict_sampling_only: holds
      verdict: inconclusive
      fraction_of_samples_higher_at_low_level: 1.0
    - water_level_low: 0.18
      water_level_high: 0.25
      mean_difference: 0.08950482930069364
      sampling_ci:
      - 0.08938377696731678
      - 0.08962588163407051
      ci:
      - 0.07527653298590156
      - 0.10342142611254711
      discretisation_error: 0.3356
      combined_interval:
      - -0.2603234670140985
      - 0.43902142611254713
      exceeds_combined_uncertainty: false
      verdict_sampling_only: holds
      verdict: inconclusive
      fraction_of_samples_higher_at_low_level: 1.0
    exceeds_combined_uncertainty: 0
  capture_rate_debris:
    verdict: inconclusive
    pairs:
    - water_level_low: 0.11
      water_level_high: 0.18
      mean_difference: -0.007198341152417999
      sampling_ci:
      - -0.007246745325967411
      - -0.007149936978868587
      ci:
      - -0.014702723750599066
      - 0.0003125820688479669
      discretisation_error: 0.2082
      combined_interval:
      - -0.22290272375059905
      - 0.20851258206884796
      exceeds_combined_uncertainty: false
      verdict_sampling_only: does not hold
      verdict: inconclusive
      fraction_of_samples_higher_at_low_level: 0.0
    - water_level_low: 0.18
      water_level_high: 0.25
      mean_difference: -0.007113941180098686
      sampling_ci:
      - -0.0071640621475930364
      - -0.007063820212604336
      ci:
      - -0.011565791538352115
      - 0.0008342811513626629
      discretisation_error: 0.2082
      combined_interval:
      - -0.2197657915383521
      - 0.20903428115136266
      exceeds_combined_uncertainty: false
      verdict_sampling_only: does not hold
      verdict: inconclusive
      fraction_of_samples_higher_at_low_level: 0.0
    exceeds_combined_uncertainty: 0
  statement: 'Shibata et al. 2026: the lower the water level, the higher the debris
    capture rate; on the Monte Carlo surface results: inconclusive; on the simulated
    cases: 2 of 54 adjacent water-level pairs higher at the lower level, 38 equal.
    The water-level effect on C_cap^df exceeds the combined uncertainty (Monte Carlo
    sampling, the surface''s prediction uncertainty, the discretisation error) at
    0 of 2 adjacent level steps (0 with the higher capture rate at the lower level,
    0 with the lower)'
