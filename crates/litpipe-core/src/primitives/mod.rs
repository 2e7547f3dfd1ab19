//! Built-in primitives (placeholder while the generators are written).
