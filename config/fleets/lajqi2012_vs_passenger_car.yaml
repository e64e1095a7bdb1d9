# The paper's study for two vehicles, the paper's terrain vehicle and a passenger car: the road,
# speeds, simulation and Sobol settings of config/config.yaml (which Snakemake reads first) for
# each, one study per vehicle (results/lajqi2012_vs_passenger_car_lajqi2012/ and ..._passenger_car/)
# and their comparison in results/fleets/lajqi2012_vs_passenger_car/.
#   snakemake -j2 --configfile config/fleets/lajqi2012_vs_passenger_car.yaml
fleet:
  name: lajqi2012_vs_passenger_car
  vehicles:
    - config/vehicles/lajqi2012.yaml
    - config/vehicles/passenger_car.yaml
