"""Analysis of sampled responses: Poincare sections, spectra, regimes, efficiencies."""
from .signals import amplitude_spectrum, hermite_sample, peak_to_peak, poincare_section, poincare_times

__all__ = ["amplitude_spectrum", "hermite_sample", "peak_to_peak", "poincare_section", "poincare_times"]
