"""stt: actuator-aware spatiotemporal tubes (Patra & Krishna), the Das et al. baseline,
prescribed-performance tracking and the reproducible comparison of the two."""

__version__ = "0.1.0"
