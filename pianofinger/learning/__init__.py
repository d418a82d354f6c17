"""Learning the model's cost weights from fingered scores (docs/learning.md)."""

from pianofinger.learning.fit import FitResult, fit_params, training_files

__all__ = ["FitResult", "fit_params", "training_files"]
