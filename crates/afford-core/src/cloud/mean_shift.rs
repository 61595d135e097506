//! Mean shift with a flat kernel (scikit-learn MeanShift's definition).
