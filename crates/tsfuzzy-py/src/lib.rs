//! # tsfuzzy-py
//!
//! The Python package's native module, `tsfuzzy._tsfuzzy` (built by
//! maturin from `pyproject.toml`: `pip install .`). [`data`] is what it
//! does, in plain Rust; the PyO3 layer (feature `python`, off by default
//! so that the workspace never compiles PyO3) only converts arguments and
//! results, releases the GIL during runs and sweeps, and turns errors into
//! `tsfuzzy.TsfuzzyError`, a `ValueError`. The Python side
//! (`python/tsfuzzy/`) adds the result object, pandas, matplotlib and
//! Jupyter, and the curated `.pyi` stubs.
#![warn(missing_docs)]

pub mod data;

#[cfg(feature = "python")]
mod binding;
#[cfg(feature = "python")]
mod convert;
