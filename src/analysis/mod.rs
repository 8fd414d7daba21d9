//! Trim, linearization, modal analysis and LQR design on the model of [`crate::model`].
