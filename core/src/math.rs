//! The f32 functions the core uses, in one place so the backend is a build choice.
//!
//! Default: libm (correctly rounded or within an ulp or so; the golden files and
//! exact-value tests depend on it). With the `micromath` feature, sqrt and the trig
//! family (`sin`, `cos`, `sincos`, `atan`, `atan2`, `hypot`) come from micromath's
//! fast approximations instead; floor/ceil/round/pow stay on libm either way (grid
//! indices and wire quantisation need them exact). The measured speed and accuracy
//! cost of both: `cargo bench -p auvplan-tests --bench mathlib [--features micromath]`.
//! Measured on x86-64, micromath is no faster where the core spends its time, and its
//! ~6 % sqrt and 1e-3 sin/cos errors move clearances and trajectories: not for flight.
//!
//! Every function is total: finite or not, any input returns (NaN where libm does; the
//! micromath approximations may return a finite value for an infinite input).

/// The backend compiled in: `"libm"` or `"micromath"`.
pub const BACKEND: &str = if cfg!(feature = "micromath") {
    "micromath"
} else {
    "libm"
};

/// Square root.
#[inline]
pub fn sqrtf(x: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::sqrt(x);
    #[cfg(not(feature = "micromath"))]
    return libm::sqrtf(x);
}

/// Sine (radians).
#[inline]
pub fn sinf(x: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::sin(x);
    #[cfg(not(feature = "micromath"))]
    return libm::sinf(x);
}

/// Cosine (radians).
#[inline]
pub fn cosf(x: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::cos(x);
    #[cfg(not(feature = "micromath"))]
    return libm::cosf(x);
}

/// `(sin x, cos x)`.
#[inline]
pub fn sincosf(x: f32) -> (f32, f32) {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::sin_cos(x);
    #[cfg(not(feature = "micromath"))]
    return libm::sincosf(x);
}

/// Arctangent, in `[-pi/2, pi/2]`.
#[inline]
pub fn atanf(x: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::atan(x);
    #[cfg(not(feature = "micromath"))]
    return libm::atanf(x);
}

/// `atan2(y, x)`, in `[-pi, pi]` (the core passes `(east, north)` for a compass bearing).
#[inline]
pub fn atan2f(y: f32, x: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::atan2(y, x);
    #[cfg(not(feature = "micromath"))]
    return libm::atan2f(y, x);
}

/// `sqrt(x^2 + y^2)` (libm's avoids overflow; micromath's squares directly).
#[inline]
pub fn hypotf(x: f32, y: f32) -> f32 {
    #[cfg(feature = "micromath")]
    return micromath::F32Ext::hypot(x, y);
    #[cfg(not(feature = "micromath"))]
    return libm::hypotf(x, y);
}

/// Largest integer `<= x` (always libm: exact, and it grid-indexes the world).
#[inline]
pub fn floorf(x: f32) -> f32 {
    libm::floorf(x)
}

/// Smallest integer `>= x` (always libm).
#[inline]
pub fn ceilf(x: f32) -> f32 {
    libm::ceilf(x)
}

/// Nearest integer, ties away from zero (always libm: current quantisation is wire
/// format and must match the host's).
#[inline]
pub fn roundf(x: f32) -> f32 {
    libm::roundf(x)
}

/// `x^y` (always libm: only the planner's rare non-integer exponent reaches it).
#[inline]
pub fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}
