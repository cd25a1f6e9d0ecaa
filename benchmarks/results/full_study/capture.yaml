meta:
  samples: 131072
  effective_samples: 8377
  sampler: sobol
  seed: 20240601
  slope_deg: 10.0
  inflow_volume: 0.2960000000000001
  source: joint samples of results/rheology/parameters.nc (10000)
  truncated_to_box: true
  probability_inside_box: 0.8377
  allow_extrapolation: false
  chosen_models:
    overflow_volume: linear_interactions
    overflow_volume_debris: log_interactions
  cases_check:
    adjacent_pairs: 54
    higher_at_lower_level: 4
    equal: 31
    lower_at_lower_level: 19
  warnings: []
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
      mean: 0.7949857667374762
      std: 0.0424371756928445
      quantiles:
        '0.05': 0.7334524838332084
        '0.25': 0.7614585319849797
        '0.5': 0.7894260279711905
        '0.75': 0.8256201052957688
        '0.95': 0.8727174683005214
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.4158935546875
          ci:
          - 0.405379875340012
          - 0.4264843364232888
        '0.9':
          p: 0.0001220703125
          ci:
          - 2.1887223608570735e-05
          - 0.0006805034450662976
        '0.95':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.18':
      mean: 0.7097046925675459
      std: 0.04549301358229189
      quantiles:
        '0.05': 0.6437848158211641
        '0.25': 0.6738394705528388
        '0.5': 0.7037191426786839
        '0.75': 0.7422713638527005
        '0.95': 0.7931287319958298
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.0333709716796875
          ci:
          - 0.029733715468751153
          - 0.03743599787186991
        '0.9':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.95':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.25':
      mean: 0.6244236183976155
      std: 0.048552740835480473
      quantiles:
        '0.05': 0.5540612837400072
        '0.25': 0.5861279287232148
        '0.5': 0.6180909961386485
        '0.75': 0.6591254431098196
        '0.95': 0.7135856897728112
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.9':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
        '0.95':
          p: 0.0
          ci:
          - 2.710505431213761e-20
          - 0.00045836194844743833
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
  capture_rate_debris:
    '0.11':
      mean: 0.9804104634548958
      std: 0.006521866393045825
      quantiles:
        '0.05': 0.968293048193267
        '0.25': 0.9763090251821487
        '0.5': 0.9812405254789337
        '0.75': 0.9854042725844787
        '0.95': 0.989588978701506
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.18':
      mean: 0.9880974051834085
      std: 0.004723265508531094
      quantiles:
        '0.05': 0.9791804496858352
        '0.25': 0.9851525641823645
        '0.5': 0.988765623237648
        '0.75': 0.991736142255375
        '0.95': 0.9945870508522368
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.0
    '0.25':
      mean: 0.9957775236852897
      std: 0.0029673175468604655
      quantiles:
        '0.05': 0.990096822546938
        '0.25': 0.9940441204722072
        '0.5': 0.9962674846187398
        '0.75': 0.9980945304607454
        '0.95': 0.9997031130300834
      exceedance:
        '0.5':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.8':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.9':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
        '0.95':
          p: 1.0
          ci:
          - 0.9995416380515524
          - 0.9999999999999999
      fraction_below_0: 0.0
      overflow_clipped_to_0: 0.02611541748046875
finding:
  capture_rate:
    verdict: holds
    pairs:
    - water_level_low: 0.11
      water_level_high: 0.18
      mean_difference: 0.0852810741699303
      ci:
      - 0.08521497722450118
      - 0.08534717111535943
      fraction_of_samples_higher_at_low_level: 1.0
    - water_level_low: 0.18
      water_level_high: 0.25
      mean_difference: 0.08528107416993035
      ci:
      - 0.08521497722450122
      - 0.08534717111535947
      fraction_of_samples_higher_at_low_level: 1.0
  capture_rate_debris:
    verdict: does not hold
    pairs:
    - water_level_low: 0.11
      water_level_high: 0.18
      mean_difference: -0.007686941728512761
      ci:
      - -0.007726375336965481
      - -0.00764750812006004
      fraction_of_samples_higher_at_low_level: 0.0
    - water_level_low: 0.18
      water_level_high: 0.25
      mean_difference: -0.007680118501881123
      ci:
      - -0.00771969381485244
      - -0.007640543188909806
      fraction_of_samples_higher_at_low_level: 0.0
  statement: 'abstract: the lower the water level, the higher the debris capture rate;
    on the Monte Carlo surface results: does not hold; on the simulated cases: 4 of
    54 adjacent water-level pairs higher at the lower level, 31 equal. The intervals
    are Monte Carlo intervals; they leave out the surface''s own fit error'
