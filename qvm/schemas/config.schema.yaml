$schema: "https://json-schema.org/draft/2020-12/schema"
title: qvm study configuration
description: >-
  One study of a quarter-vehicle model (docs/design.md, section 2); every quantity in SI units
  unless the key says otherwise, its unit in square brackets in its description. study and
  vehicle are required (no default); every other key has one. Checked in qvm.study.config besides this
  schema: sobol.n_base a power of two, durations whole numbers of steps and long enough for the
  road, dt fine enough for the bumps, the sine and the vehicle's modes, the time-series rate
  dividing 1/dt, and the vehicle file against its own schema (vehicle.schema.yaml).
type: object
additionalProperties: false
required: [study, vehicle]
properties:
  study:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
    maxLength: 100
    description: Study name, letters, digits and _ . - (no path); results go to results/<study>/; required.
  vehicle:
    type: string
    minLength: 1
    description: >-
      Path of the vehicle file (YAML, vehicle.schema.yaml), relative to the project root where
      Snakemake runs; qvm check looks for a relative path in the working directory, then in the
      config file's folder and its parents; required.
  replace_results:
    type: boolean
    default: false
    description: >-
      Let this run replace results/<study>/ although they were made with another vehicle file
      (refused otherwise, naming both: the usual cause is a --config vehicle=... without
      study=...); a permission of one run, not a setting of the study, so it is left out of the
      resolved config and its hash.
  accept_implausible_units:
    type: boolean
    default: false
    description: >-
      Run although a vehicle parameter or a road profile has a magnitude that looks like a unit
      slip (a stiffness in kN/m or N/mm, a mass in grams or tonnes, a profile whose roughness says
      millimetres; qvm.vehicle.parameters.PLAUSIBLE_RANGES, qvm.road.profile.PLAUSIBLE_MAX_ROUGHNESS).
      Refused otherwise, naming the key, the value and the unit it looks like; with true the
      study runs and warns. A permission of one run, left out of the resolved config and its hash.
  mlflow_tracking_uri:
    type: string
    default: ""
    # the schemes MLflow 3's tracking store registry accepts (mlflow.tracking._tracking_service.utils),
    # less the bare path (write file:) and the Unity Catalog ones, which its client refuses
    pattern: "^$|^(file:|sqlite:|https?://|databricks($|://)|(postgresql|mysql|mssql)(\\+[A-Za-z0-9_]+)?://)"
    description: >-
      MLflow tracking URI: every workflow run that writes a manifest also logs an MLflow run in the
      experiment named after the study (qvm.runs.mlflow). Empty: the environment variable
      MLFLOW_TRACKING_URI if set, else off. A scheme MLflow accepts: file:, sqlite:, http://,
      https://, databricks, postgresql://, mysql://, mssql:// (a driver as in postgresql+psycopg2://).
      A setting of where runs are logged, not of the study, so it is left out of the manifest's
      config and its hash; needs the mlflow extra (pip install -e '.[mlflow]').
  fleet:
    type: object
    additionalProperties: false
    required: [name, vehicles]
    description: >-
      A study over several vehicles (qvm.stages.fleet; workflow/rules/fleet.smk): every other key of
      the config applies to each vehicle, whose study is named <fleet name>_<vehicle file stem>
      and written to results/<that study>/ as a one-vehicle study would be; the comparison goes
      to results/fleets/<fleet name>/. study and vehicle are then set per vehicle. Absent (the
      default): one study, of study and vehicle.
    properties:
      name:
        type: string
        pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]*$"
        maxLength: 60
        description: Fleet name, letters, digits and _ . - (no path); the prefix of each vehicle's study name.
      vehicles:
        description: >-
          The vehicle files (paths relative to the project root, as vehicle), or one folder
          whose *.yaml files are the fleet, in name order; at least one vehicle, no two with
          the same name or file stem.
        oneOf:
          - type: array
            minItems: 1
            items: {type: string, minLength: 1}
          - type: string
            minLength: 1
  road:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      The road, defined over distance (qvm.road.road_from_config), of a type: bumps (the
      default: the paper's cosine bumps, bumps and length), iso8608 (a generated ISO 8608 road:
      class or gd_n0, length, seed, optional waviness and band) or csv (a profile CSV: path,
      optional moving_average and allow_offset). A key of another type is refused, except the
      bumps and length a lower config layer (config/config.yaml) gives, which a road of another
      type drops. A generated road or a profile must be at least as long as the fastest speed
      (speeds_kmh, oat.speed_kmh) times simulation.duration.
    properties:
      type:
        type: string
        enum: [bumps, iso8608, csv]
        description: "The kind of road: bumps (absent: bumps), iso8608 or csv."
      length:
        type: number
        exclusiveMinimum: 0
        maximum: 1000000
        default: 27.78
        description: >-
          Road length [m]. Bumps: for bookkeeping, the simulation must last long enough to cover
          it at the slowest speed. iso8608: the generated road's length (it repeats beyond it),
          at least the fastest speed times simulation.duration.
      bumps:
        type: array
        minItems: 1
        description: Cosine bumps H/2 (1 - cos(2 pi (x - start)/length)) on [start, start + length].
        default:
          - {start: 11.11, length: 1.39, height: 0.05}
          - {start: 23.61, length: 1.39, height: 0.10}
        items:
          type: object
          additionalProperties: false
          required: [start, length, height]
          properties:
            start: {type: number, minimum: 0, maximum: 100000, description: "Distance of the bump's start from the road origin [m]"}
            length: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "Bump length along the road [m]"}
            height: {type: number, minimum: -1, maximum: 1, description: "Bump height, negative for a pothole [m]"}
      class:
        type: string
        enum: [A, B, C, D, E, F, G, H]
        description: "iso8608: the ISO 8608 class, its geometric-mean G_d(n0) (A = 16e-6 m^3, x4 a class); or give gd_n0."
      gd_n0:
        type: number
        exclusiveMinimum: 0
        maximum: 1
        description: "iso8608: G_d(n0), the displacement PSD at n0 = 0.1 cycles/m [m^3]; or give class."
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        description: "iso8608: seed of the road's random phases; the same seed and length give the same road at every speed [-]"
      waviness:
        type: number
        exclusiveMinimum: 0
        maximum: 5
        description: "iso8608: waviness w of G_d(n) = G_d(n0) (n/n0)^-w; absent: 2 [-]"
      band:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 100, description: "Spatial frequency [cycles/m]"}
        description: "iso8608: spatial band (n_lo, n_hi) of the generated road, increasing; absent: [0.011, 2.83] [cycles/m]"
      path:
        type: string
        minLength: 1
        description: >-
          csv: the profile CSV (header distance,height, metres), relative to the project root
          where Snakemake runs (qvm check also looks in the config file's folder and its parents,
          as for vehicle).
      moving_average:
        type: boolean
        description: "csv: smooth the profile by the 250 mm moving average of ASTM E1926 (absent: false)."
      allow_offset:
        type: boolean
        description: "csv: accept a profile whose first distance is not 0 m; the road starts at its first sample (absent: false)."
      sha256:
        type: string
        pattern: "^[0-9a-f]{64}$"
        description: >-
          csv: sha256 of the profile file. qvm fills it in when it checks the config, so the
          resolved config (its hash in run.json, the jobs' params) changes with the file's
          content; given, it must match the file.
  roads:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$", maxLength: 40}
    additionalProperties: {$ref: "#/properties/road"}
    description: >-
      Several roads, a study dimension (qvm.stages.roads; workflow/rules/roads.smk): name -> a
      road as the road key takes it. The study runs once per road, as study <study>_<name> in
      results/<study>_<name>/, and the roads are compared in results/<study>/roads/. Names are
      letters, digits, _ and - (a folder name). Not with road (set in the same or a later
      config layer) nor with fleet. Absent (the default): one road, the road key.
  speeds_kmh:
    type: array
    minItems: 1
    uniqueItems: true
    default: [10, 20, 40]
    items: {type: number, exclusiveMinimum: 0, maximum: 300, description: "Vehicle speed [km/h]"}
    description: Vehicle speeds of the speeds and Sobol stages [km/h].
  tire_models:
    type: array
    minItems: 1
    uniqueItems: true
    items: {enum: [linear, liftoff]}
    default: [linear, liftoff]
    description: "Tyre contact models of the speeds and Sobol stages: linear (the paper's, pulls when f_z < 0) and liftoff (pushes only, the wheel can fly)."
  simulation:
    type: object
    additionalProperties: false
    default: {}
    description: The full-rate time grid of every run over the road.
    properties:
      dt:
        type: number
        exclusiveMinimum: 0
        maximum: 0.01
        default: 0.001
        description: Time step of the full-rate grid [s].
      duration:
        type: number
        exclusiveMinimum: 0
        maximum: 3600
        default: 12.0
        description: Simulated time of each run over the road [s], a whole number of steps.
      settle:
        type: [number, "null"]
        minimum: 0
        maximum: 3600
        default: null
        description: >-
          Settling time of the ride metrics of the Sobol stage [s]: with a ride metric in
          sobol.metrics, every Sobol run also computes the solver's ride metrics (qvm.measures.columns,
          comfort=True), and its stationary metrics (rms_body_acc and the RMS ride metrics) use
          t >= settle. null (the default): none without a ride metric; with one, the reference
          vehicle's settling time (qvm.measures.spectral.settling_time, 3.9 s for the paper's vehicle, as
          the ride stage's; the softest corners of Table 3 settle in up to 22 s), rounded to a
          whole step. A number needs a ride metric in sobol.metrics.
  verification:
    type: object
    additionalProperties: false
    default: {}
    description: The paper's verification input z_r = amplitude sin(omega t).
    properties:
      amplitude: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.1, description: "Sine amplitude [m]"}
      omega: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 2.0, description: "Angular frequency [rad/s]"}
      duration: {type: number, exclusiveMinimum: 0, maximum: 3600, default: 20.0, description: "Simulated time [s]"}
  oat:
    type: object
    additionalProperties: false
    default: {}
    description: The one-at-a-time study of the paper (Figs 12-14), each parameter over its range.
    properties:
      speed_kmh:
        oneOf:
          - {type: number, exclusiveMinimum: 0, maximum: 300}
          - type: array
            minItems: 1
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0, maximum: 300, description: "Speed of the one-at-a-time runs [km/h]"}
        default: 10
        description: >-
          Speed or speeds of the one-at-a-time runs [km/h]: one number (the paper's 10 km/h) or a
          list, e.g. the study's speeds_kmh. Figs 12-14 are drawn at the first speed under their
          names (figures/fig12_oat_body_acceleration.png, ...) and at each other speed v as
          figures/fig12_oat_body_acceleration_v<v>.png; summary.md gives each parameter's change of
          every metric at its lower and upper limit at each speed. oat/oat.parquet holds every speed
          (its speed_kmh column).
  sobol:
    type: object
    additionalProperties: false
    default: {}
    description: The global Sobol sensitivity study (Saltelli's scheme, SALib's estimators).
    properties:
      n_base:
        type: integer
        minimum: 2
        maximum: 1048576
        default: 1024
        description: Base samples N of Saltelli's scheme, a power of two [-]; runs per speed are N (2D + 2) with second order.
      second_order: {type: boolean, default: true, description: "Compute second-order indices S2"}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 20120901, description: "Seed of the scrambled Sobol' sequence [-]"}
      bootstrap: {type: integer, minimum: 10, maximum: 100000, default: 500, description: "Bootstrap resamples of the confidence intervals [-]"}
      bootstrap_seed: {type: integer, minimum: 1, maximum: 4294967295, default: 8608, description: "Seed of the bootstrap, not 0, which SALib takes as unseeded [-]"}
      confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95, description: "Confidence level of the intervals [-]"}
      chunk_size: {type: integer, minimum: 1, maximum: 10000000, default: 65536, description: "Samples per simulation job [-]; sets the number of jobs (a job holds one batch of time series at a time, so its memory does not grow with it)"}
      timeseries_rate_hz:
        type: number
        minimum: 0
        maximum: 1000
        default: 50
        description: Sample rate of the stored Sobol time series [Hz], dividing 1/dt; 0 stores none.
      metrics:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [peak_body_acc, rms_body_acc, peak_tire_force, min_tire_force, max_travel, contact_loss_s, contact_loss_events, max_compression, max_extension, peak_dlc, rms_weighted_body_acc, vdv, mtvv, crest_factor, rms_tire_force, dlc, rms_travel]}
        default: [peak_body_acc, rms_body_acc, peak_tire_force, peak_dlc, min_tire_force, max_travel, contact_loss_s]
        description: >-
          Metrics whose Sobol indices are computed (names and units: qvm.measures.columns; peak_dlc
          is peak_tire_force over the static load, for comparing vehicles of different mass): the core metrics, and the solver's ride
          metrics (ISO 2631-1 rms_weighted_body_acc, vdv, mtvv, crest_factor; rms_tire_force,
          dlc, rms_travel), computed only when one is named here (see simulation.settle).
      timeseries_channels:
        type: string
        enum: [needed, all]
        default: needed
        description: >-
          Channels of the stored Sobol time series besides sample and t: needed (the default)
          stores those an analysis reads, sobol.time_channels (the time-resolved indices); all
          stores every channel (z_r, z_u, z_s, v_u, v_s, a_u, a_s, f_tire, f_z, travel), about
          three times the disk space and write time.
      time_channels:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [z_r, z_u, z_s, v_u, v_s, a_u, a_s, f_tire, f_z, travel]}
        default: [a_s, f_tire, travel]
        description: >-
          Stored channels whose time-resolved and aggregated Sobol indices are computed
          (sobol/indices_time.parquet, sobol/indices_aggregated.parquet); none without stored
          series (timeseries_rate_hz 0).
      moment_free:
        type: boolean
        default: false
        description: >-
          Also compute Borgonovo's delta and PAWN (SALib) of every metric on the Sobol design
          (sobol/indices_moment_free.parquet), and rank degenerate metrics in summary.md by delta.
          Off by default: delta's kernel density bootstrap costs about 170 job-seconds at N = 1024
          (six times the rest of the default study).
      delta_resamples:
        type: integer
        minimum: 2
        maximum: 10000
        default: 50
        description: >-
          Bootstrap resamples of Borgonovo's delta (SALib.analyze.delta, one kernel density
          estimate per bin and resample: its cost grows with this) [-].
      pawn_slices:
        type: integer
        minimum: 2
        maximum: 100
        default: 10
        description: Conditioning intervals of PAWN (SALib.analyze.pawn, its S) [-].
      exceedance:
        type: array
        default: []
        description: >-
          Exceedances whose Sobol indices are computed on the Sobol design: the indicator
          1[metric > threshold] of each run (sobol/indices_exceedance.parquet) and the exceedance
          probability P with its binomial standard error (sobol/exceedance.parquet, from the 2N
          runs of the A and B matrices). Empty (the default): none.
        items:
          type: object
          additionalProperties: false
          required: [metric, threshold]
          properties:
            metric: {enum: [peak_body_acc, rms_body_acc, peak_tire_force, min_tire_force, max_travel, contact_loss_s, contact_loss_events], description: "The metric compared with the threshold"}
            threshold: {type: number, minimum: -1.0e+9, maximum: 1.0e+9, description: "Threshold the metric must exceed (strictly) [the metric's unit: m/s^2, N, m, s or 1]"}
  screening:
    type: object
    additionalProperties: false
    default: {}
    description: Cheap screening of the parameters before (or instead of) the Sobol study.
    properties:
      morris:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          Morris elementary effects (SALib.sample.morris, SALib.analyze.morris) on a design of
          their own, r (D + 1) runs per speed and tyre model over the study's road:
          screening/morris.parquet (mu, mu*, its bootstrap half-width and sigma, in each
          metric's unit per full range of the parameter) and figures/morris_<tyre>.png.
        properties:
          trajectories:
            type: integer
            minimum: 0
            maximum: 100000
            default: 0
            description: Trajectories r [-]; 0 (the default) turns the screening off, else at least 2 (20 is usual).
            not: {const: 1}
          levels:
            type: integer
            minimum: 2
            maximum: 100
            multipleOf: 2
            default: 4
            description: Grid levels p of the design, even [-]; each step moves a parameter by p / (2 (p - 1)) of its range.
          seed: {type: integer, minimum: 0, maximum: 4294967295, default: 19910501, description: "Seed of the design and of the bootstrap of mu* [-]"}
          bootstrap: {type: integer, minimum: 10, maximum: 100000, default: 1000, description: "Bootstrap resamples of mu*'s interval [-]"}
          confidence: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.95, description: "Confidence level of mu*'s interval [-]"}
          speeds_kmh:
            type: [array, "null"]
            minItems: 1
            uniqueItems: true
            items: {type: number, exclusiveMinimum: 0, maximum: 300, description: "Vehicle speed [km/h]"}
            default: null
            description: Speeds of the screening [km/h]; null (the default) the study's speeds_kmh.
          metrics:
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [peak_body_acc, rms_body_acc, peak_tire_force, min_tire_force, max_travel, contact_loss_s, contact_loss_events]}
            default: [peak_body_acc, rms_body_acc, peak_tire_force, min_tire_force, max_travel, contact_loss_s]
            description: Metrics whose elementary effects are computed.
  figures:
    type: object
    additionalProperties: false
    default: {}
    description: The PNG figures.
    properties:
      dpi: {type: integer, minimum: 50, maximum: 600, default: 120, description: "Resolution of the PNG figures [dots per inch]"}
  ride:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      The ride stage (qvm.stages.ride, docs/ride.md): the vehicle on ISO 8608 random roads, its
      stationary ride measures by the spectral route (reference, one at a time, Sobol) and the
      reference vehicle in the time domain. Checked in qvm.stages.ride.check_ride besides this
      schema: n_base a power of two, band edges increasing, the road long enough for the fastest
      speed, the settling time leaving an MTVV window, simulation.dt below the Wk limit.
    properties:
      classes:
        type: array
        uniqueItems: true
        items: {enum: [A, B, C, D, E, F, G, H]}
        default: []
        description: >-
          ISO 8608 road classes, each its geometric-mean G_d(n0) (A = 16e-6 m^3, x4 a class);
          empty (the default): no ride stage.
      speeds_kmh:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: number, exclusiveMinimum: 0, maximum: 300, description: "Vehicle speed [km/h]"}
        default: [20, 40, 60, 72, 90]
        description: Speeds of the ride stage [km/h].
      band:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 100, description: "Spatial frequency [cycles/m]"}
        default: [0.011, 2.83]
        description: Spatial band (n_lo, n_hi) of the road spectrum, increasing [cycles/m].
      waviness:
        type: number
        exclusiveMinimum: 0
        maximum: 5
        default: 2.0
        description: Waviness w of G_d(n) = G_d(n0) (n/n0)^-w [-].
      n_base:
        type: integer
        minimum: 2
        maximum: 1048576
        default: 1024
        description: >-
          Base samples N of the ride Sobol design, a power of two [-]; N (D + 2) parameter sets
          (first and total order), one batched spectral evaluation per class and speed.
      metrics:
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [rms_body_acc, rms_weighted_body_acc, rms_tire_force, dlc, rms_travel]}
        default: [rms_weighted_body_acc, dlc, rms_travel]
        description: Stationary metrics whose one-at-a-time swings and Sobol indices are computed.
      time_domain:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          The reference vehicle simulated on one generated road per class (the same seed for
          every class), next to the linear spectral values.
        properties:
          duration: {type: number, exclusiveMinimum: 0, maximum: 3600, default: 200.0, description: "Simulated time of each run [s], a whole number of simulation.dt"}
          road_length: {type: number, exclusiveMinimum: 0, maximum: 1000000, default: 5000.0, description: "Length of the generated road [m], at least the fastest speed times duration"}
          seed: {type: integer, minimum: 0, maximum: 4294967295, default: 7, description: "Seed of the road's random phases [-]"}
          settle:
            type: [number, "null"]
            minimum: 0
            maximum: 3600
            default: null
            description: >-
              Time dropped at the start of the stationary measures [s]; null: the vehicle's
              settling time (qvm.measures.spectral.settling_time, 3.9 s for the paper's vehicle).
          tire_models:
            type: array
            minItems: 1
            uniqueItems: true
            items: {enum: [linear, liftoff]}
            default: [linear, liftoff]
            description: Tyre models of the time-domain runs (linear checks the spectral route, liftoff the tyre that only pushes).
      sobol_time_domain:
        type: object
        additionalProperties: false
        default: {}
        description: >-
          Sobol indices of the lift-off tyre by simulation, which the spectral route cannot give:
          every parameter set of the ride design (ride.n_base, the same sets as the spectral
          indices) simulated on each class's generated road of time_domain (its seed for every
          sample: common random numbers, so the indices are of a deterministic function), the
          solver's in-loop ride metrics after time_domain.settle, metrics only. One job per
          (speed, chunk of chunk_size samples) holding every class. Checked in
          qvm.stages.ride.check_ride: duration a whole number of simulation.dt steps, the road
          long enough and the settled record at least the MTVV window.
        properties:
          tire_models:
            type: array
            uniqueItems: true
            items: {enum: [liftoff]}
            default: [liftoff]
            description: >-
              Tyre models simulated for Sobol indices; [] for none. The linear tyre's indices are
              the spectral route's (exact, no realisation noise), so only liftoff is offered.
          duration:
            type: [number, "null"]
            exclusiveMinimum: 0
            maximum: 3600
            default: null
            description: >-
              Simulated time of each run [s], a whole number of simulation.dt; null:
              ride.time_domain.duration (200 s: about 1-2 % sampling error of an RMS, 1 sigma).
          chunk_size:
            type: integer
            minimum: 1
            maximum: 1048576
            default: 2048
            description: >-
              Parameter sets per job [-], each simulated on every class and tyre model; sets the
              number of jobs per speed (metrics only, so a job's memory does not grow with it).
  optimize:
    type: object
    additionalProperties: false
    default: {}
    description: >-
      The optimize stage (qvm.stages.optimize, docs/guide/optimisation.md): Pareto-optimal and
      robust design of the suspension, one NSGA-II run (pymoo; differential evolution for one
      objective) per named problem. Checked in qvm.study.optimize.check_optimize besides this
      schema: metric and parameter names, bounds inside the physical range, constraints that
      parse, metrics the problem's route can give, robust mode only with a vehicle file's
      distributions.
    properties:
      problems:
        type: object
        default: {}
        description: >-
          Design problems by name (the name is a results folder, optimize/<name>/); empty (the
          default): no optimize stage.
        propertyNames: {pattern: "^[A-Za-z0-9_-]+$"}
        additionalProperties:
          type: object
          additionalProperties: false
          required: [objectives, vary]
          properties:
            objectives:
              type: array
              minItems: 1
              maxItems: 3
              uniqueItems: true
              items: {type: string, description: "A metric name, minimised (its SI unit)"}
              description: Metrics to minimise, 1 to 3 (NSGA-II for 2 or 3).
            vary:
              type: array
              minItems: 1
              uniqueItems: true
              items: {enum: [k_s, c_d, k_t, m_s, m_u]}
              description: Design variables; the other parameters stay at the vehicle's reference values.
            bounds:
              type: object
              default: {}
              description: >-
                Bounds [lower, upper] of design variables in their SI unit (N/m, N*s/m, kg);
                default the vehicle file's ranges.
              additionalProperties:
                type: array
                minItems: 2
                maxItems: 2
                items: {type: number, exclusiveMinimum: 0, description: "A bound [the parameter's SI unit]"}
            constraints:
              type: array
              default: []
              items: {type: string, description: "'M<=X' [the metric's SI unit], or 'P(M>X)<=p' in robust mode"}
              description: Upper bounds on metrics, 'rms_travel<=0.01'; reliability 'P(dlc>0.3)<=0.05' with robust.
            road:
              type: string
              default: study
              description: >-
                'study' (the study config's road: the paper's bumps by default), 'iso8608:<class
                letter A-H | G_d(n0) in m^3>' (default band 0.011-2.83 cycles/m, w = 2), or a
                profile CSV path 'distance,height' [m].
            speeds_kmh:
              type: array
              minItems: 1
              uniqueItems: true
              items: {type: number, exclusiveMinimum: 0, maximum: 300, description: "Vehicle speed [km/h]"}
              default: [72]
              description: Operating speeds; a design is judged by its worst case over them [km/h].
            aggregate:
              enum: [worst, mean]
              default: worst
              description: How the speeds combine for each metric, the largest value or the mean.
            tire:
              enum: [linear, liftoff]
              default: linear
              description: Tyre contact of the problem's runs.
            duration:
              type: [number, "null"]
              exclusiveMinimum: 1
              maximum: 3600
              default: null
              description: >-
                Time-domain run [s]; null: 12 s on bumps, the road's end on a profile, settling
                time + 60 s on a generated ISO 8608 road.
            robust:
              type: [object, "null"]
              default: null
              additionalProperties: false
              description: >-
                Robust mode: each metric as mean + k std over the vehicle file's distributions
                taken as tolerances around each candidate (one fixed sample); null: nominal.
              properties:
                k:
                  type: number
                  minimum: 0
                  maximum: 10
                  default: 2.0
                  description: k of mean + k std [-].
                samples:
                  type: integer
                  minimum: 8
                  maximum: 65536
                  default: 64
                  description: Size of the fixed tolerance sample [-].
      population:
        type: integer
        minimum: 4
        maximum: 10000
        default: 40
        description: Population size of every problem [-].
      generations:
        type: integer
        minimum: 1
        maximum: 10000
        default: 60
        description: Generations of every problem [-]; evaluations = population x generations.
      seed:
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 1
        description: Seed of the optimiser, the tolerance sample and a generated road [-].
