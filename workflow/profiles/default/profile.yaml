# Laptop profile (docs/design.md, section 7): snakemake --profile workflow/profiles/default
# Snakemake does not pick this up by itself (it looks for profiles/default/ next to the
# Snakefile, which is at the top of the repository); `make run` passes -j2 directly instead.
cores: 2
# sobol_chunk runs one numba thread per job (threads: 1 in workflow/rules/sobol.smk): two
# chunks side by side keep both cores busy, also through each job's start-up and writing,
# which one two-thread job at a time would leave to one core (measured: 20 s against 27 s
# for the six chunks of the default study)
rerun-incomplete: true
printshellcmds: true
