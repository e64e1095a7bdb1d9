$schema: "https://json-schema.org/draft/2020-12/schema"
title: qvm vehicle file
description: >-
  One quarter-vehicle (docs/design.md, section 2): its reference parameters, their ranges for the
  one-at-a-time and Sobol studies, and optional nonlinear suspension elements; SI units, the unit
  of every number in square brackets in its description. Checked in qvm.vehicle.parameters besides this
  schema: each range strictly increasing and containing its reference, the damper curve's
  velocities strictly increasing from rebound to compression, its forces as many as its
  velocities, zero at zero velocity and dissipative (F v >= 0); distributions only with ranges, a
  normal distribution's mean at least 6 standard deviations above 0, a truncated normal's
  lower < mean < upper, every distribution's support containing the reference; each parameter in
  at most one group, a group name no parameter's name, at least two groups; the stroke's bump-stop gap
  below its total; magnitudes outside the
  plausible band of a road vehicle (a unit slip) warn.
type: object
additionalProperties: false
required: [name, parameters]
properties:
  name:
    type: string
    minLength: 1
    pattern: "\\S"
    description: Name of the vehicle, shown in tables, figures and run manifests; required.
  source:
    type: string
    default: ""
    description: Where the numbers come from (free text).
  parameters:
    type: object
    additionalProperties: false
    required: [k_s, c_d, k_t, m_s, m_u]
    description: Reference parameter set (Table 1 of Lajqi et al. 2012 for the paper's vehicle); required.
    properties:
      k_s: {$ref: "#/$defs/k_s"}
      c_d: {$ref: "#/$defs/c_d"}
      k_t: {$ref: "#/$defs/k_t"}
      m_s: {$ref: "#/$defs/m_s"}
      m_u: {$ref: "#/$defs/m_u"}
  ranges:
    type: [object, "null"]
    default: null
    additionalProperties: false
    required: [k_s, c_d, k_t, m_s, m_u]
    description: >-
      Lower and upper limit of every parameter (Table 3 of Lajqi et al. 2012), each containing its
      reference; null or absent: none (the study then has no one-at-a-time or Sobol stage).
    properties:
      k_s: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/k_s"}, description: "Range of k_s, the pair [lower, upper] [N/m]"}
      c_d: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/c_d"}, description: "Range of c_d, the pair [lower, upper] [N*s/m]"}
      k_t: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/k_t"}, description: "Range of k_t, the pair [lower, upper] [N/m]"}
      m_s: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/m_s"}, description: "Range of m_s, the pair [lower, upper] [kg]"}
      m_u: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/$defs/m_u"}, description: "Range of m_u, the pair [lower, upper] [kg]"}
  distributions:
    type: [object, "null"]
    default: null
    additionalProperties: false
    description: >-
      Distribution of a parameter over the Sobol study (qvm.vehicle.distributions; SALib's dists), in the
      parameter's SI unit: {dist: uniform} on its range, {dist: norm, mean, std},
      {dist: truncnorm, mean, std, lower, upper} (mean and std of the normal before truncation) or
      {dist: lognorm, median, std_ln} (std_ln the standard deviation of ln(value) [1]). A parameter
      not named is uniform on its range; null or absent, every parameter is. The one-at-a-time and
      Morris stages keep the ranges.
    properties:
      k_s: {$ref: "#/$defs/distribution", description: "Distribution of k_s over the Sobol study [N/m]"}
      c_d: {$ref: "#/$defs/distribution", description: "Distribution of c_d over the Sobol study [N*s/m]"}
      k_t: {$ref: "#/$defs/distribution", description: "Distribution of k_t over the Sobol study [N/m]"}
      m_s: {$ref: "#/$defs/distribution", description: "Distribution of m_s over the Sobol study [kg]"}
      m_u: {$ref: "#/$defs/distribution", description: "Distribution of m_u over the Sobol study [kg]"}
  groups:
    type: [object, "null"]
    default: null
    description: >-
      Groups of parameters whose Sobol indices are taken together (SALib's groups): a group name and
      the list of its parameters; a parameter not named is a group of its own, under its name. The
      design then has N (2G + 2) runs for G groups, and S1, ST, S2 are per group. Null or absent: none.
    additionalProperties:
      type: array
      minItems: 1
      uniqueItems: true
      items: {enum: [k_s, c_d, k_t, m_s, m_u]}
      description: The parameters of one group.
  stroke:
    type: [object, "null"]
    default: null
    additionalProperties: false
    required: [total]
    description: >-
      The suspension travel available, for reporting travel as a share of it (summary.md, the ride
      summary); it does not change the model (an end stop that acts is suspension.bump_stop or
      rebound_stop). Null or absent: no stroke, travel is reported in metres only.
    properties:
      total:
        type: number
        exclusiveMinimum: 0
        maximum: 2
        description: Full suspension stroke, from full rebound to bump-stop contact [m].
      bump_stop_gap:
        type: number
        exclusiveMinimum: 0
        maximum: 2
        description: >-
          Compression from static equilibrium to bump-stop contact [m], less than total; the rest,
          total - bump_stop_gap, is the extension to full rebound. Absent: suspension.bump_stop.gap
          when the file has a bump stop, else total / 2 (static equilibrium at mid-stroke).
  suspension:
    type: [object, "null"]
    default: null
    additionalProperties: false
    description: Suspension elements beyond the paper's linear spring and damper; null or absent, the paper's linear suspension.
    properties:
      damper:
        type: [object, "null"]
        default: null
        description: >-
          Damper force law for the reference c_d (a run with another c_d scales it by c_d / reference):
          either separate coefficients {compression, rebound} or a curve {velocity, force};
          null or absent, the linear damper c_d (v_u - v_s).
        if: {anyOf: [{required: [velocity]}, {required: [force]}]}
        then: {$ref: "#/$defs/damper_curve"}
        else: {$ref: "#/$defs/damper_coefficients"}
      bump_stop: {$ref: "#/$defs/stop", default: null, description: "End stop in compression, engaging once z_u - z_s passes its gap; null or absent, none."}
      rebound_stop: {$ref: "#/$defs/stop", default: null, description: "End stop in extension, engaging once z_s - z_u passes its gap; null or absent, none."}
$defs:
  k_s: {type: number, exclusiveMinimum: 0, description: "suspension spring stiffness [N/m]"}
  c_d: {type: number, exclusiveMinimum: 0, description: "suspension damping coefficient [N*s/m]"}
  k_t: {type: number, exclusiveMinimum: 0, description: "tyre vertical stiffness [N/m]"}
  m_s: {type: number, exclusiveMinimum: 0, description: "sprung mass, a quarter of the body [kg]"}
  m_u: {type: number, exclusiveMinimum: 0, description: "unsprung mass: wheel, hub, brake [kg]"}
  distribution:
    type: object
    required: [dist]
    properties:
      dist: {enum: [uniform, norm, truncnorm, lognorm], description: "kind of distribution"}
    allOf:
      - if: {properties: {dist: {const: uniform}}}
        then: {$ref: "#/$defs/uniform"}
      - if: {properties: {dist: {const: norm}}}
        then: {$ref: "#/$defs/norm"}
      - if: {properties: {dist: {const: truncnorm}}}
        then: {$ref: "#/$defs/truncnorm"}
      - if: {properties: {dist: {const: lognorm}}}
        then: {$ref: "#/$defs/lognorm"}
  uniform:
    additionalProperties: false
    properties:
      dist: {const: uniform, description: "uniform on the parameter's range"}
  norm:
    additionalProperties: false
    required: [dist, mean, std]
    properties:
      dist: {const: norm, description: "normal distribution"}
      mean: {type: number, exclusiveMinimum: 0, description: "mean [the parameter's unit]"}
      std: {type: number, exclusiveMinimum: 0, description: "standard deviation [the parameter's unit]"}
  truncnorm:
    additionalProperties: false
    required: [dist, mean, std, lower, upper]
    properties:
      dist: {const: truncnorm, description: "normal distribution truncated to [lower, upper]"}
      mean: {type: number, exclusiveMinimum: 0, description: "mean of the normal before truncation [the parameter's unit]"}
      std: {type: number, exclusiveMinimum: 0, description: "standard deviation of the normal before truncation [the parameter's unit]"}
      lower: {type: number, exclusiveMinimum: 0, description: "lower truncation limit [the parameter's unit]"}
      upper: {type: number, exclusiveMinimum: 0, description: "upper truncation limit [the parameter's unit]"}
  lognorm:
    additionalProperties: false
    required: [dist, median, std_ln]
    properties:
      dist: {const: lognorm, description: "lognormal distribution: ln(value) is normal"}
      median: {type: number, exclusiveMinimum: 0, description: "median, exp of the mean of ln(value) [the parameter's unit]"}
      std_ln: {type: number, exclusiveMinimum: 0, description: "standard deviation of ln(value) [1]"}
  damper_coefficients:
    additionalProperties: false
    required: [compression, rebound]
    properties:
      compression: {type: number, exclusiveMinimum: 0, description: "damping coefficient in compression, v_u - v_s > 0 [N*s/m]"}
      rebound: {type: number, exclusiveMinimum: 0, description: "damping coefficient in rebound, v_u - v_s < 0 [N*s/m]"}
  damper_curve:
    additionalProperties: false
    required: [velocity, force]
    properties:
      velocity:
        type: array
        minItems: 2
        items: {type: number, description: "compression velocity v_u - v_s at a node [m/s]"}
        description: Compression velocity v_u - v_s at the nodes, strictly increasing from rebound (< 0) to compression (> 0) [m/s].
      force:
        type: array
        items: {type: number, description: "damper force at a node [N]"}
        description: >-
          Damper force at the nodes, one per velocity, pushing the body up in compression, zero at
          zero velocity, F v >= 0; beyond the end nodes the end slopes continue [N].
  stop:
    type: [object, "null"]
    additionalProperties: false
    required: [gap, stiffness]
    properties:
      gap: {type: number, minimum: 0, description: "travel from static equilibrium before the stop engages [m]"}
      stiffness: {type: number, exclusiveMinimum: 0, description: "linear stiffness k of the stop, force k delta + k3 delta^3 past the gap by delta [N/m]"}
      cubic: {type: number, minimum: 0, default: 0.0, description: "progressive part k3 of the stop, 0 for a linear stop [N/m^3]"}
