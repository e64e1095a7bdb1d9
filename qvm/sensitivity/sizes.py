"""The sizes of the designs, in plain Python: the study's config checks and resource model import
them in the Snakefile's parse, without the numpy, pandas and SALib of the analyses."""

__all__ = ["LEVELS", "n_sobol_samples"]

LEVELS = (
    "lower",
    "reference",
    "upper",
)  # the one-at-a-time levels, each parameter at its limits and reference


def n_sobol_samples(n_base: int, num_vars: int, second_order: bool) -> int:
    """Model runs of Saltelli's scheme: N (2D + 2) with second order, N (D + 2) without
    (D the factors: the groups of a grouped problem, :func:`qvm.sensitivity.sobol.design_runs`)."""
    return n_base * (2 * num_vars + 2 if second_order else num_vars + 2)
