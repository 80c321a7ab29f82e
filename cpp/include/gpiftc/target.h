/* gpiftc/target.h: build-target choices shared by the C++ kernel (core.hpp) and the C API
 * (c_api.h, whose object sizes depend on them). Plain C, no includes.
 *
 * GPIFTC_NO_VSNPRINTF: a block's construction message is the name of the refused field, without
 *   the values and the prose (a pointer into flash; no buffer, no printf, whose newlib version
 *   links the heap; core.hpp, GPIFTC_FIELD_MESSAGE).
 *   The default on bare-metal targets (no __unix__, __APPLE__ or _WIN32); define GPIFTC_VSNPRINTF
 *   for formatted messages there too.
 * GPIFTC_STATUS_MESSAGE_SIZE: the bytes of each block's formatted message (default 256).
 * GPIFTC_COMPACT_TRIG: the models' float sine and cosine are the kernel's compact ones
 *   (gpiftc/trig.hpp: exact argument reduction for every float, at most 1.5 ulp) instead of libm's
 *   sinf/cosf. The default on bare-metal targets (the same test as GPIFTC_NO_VSNPRINTF); define
 *   GPIFTC_LIBM_TRIG for libm's there. double is std::sin/std::cos whatever the choice.
 * GPIFTC_PADDED_OBSERVER: the observer update is always the one product over the MaxOrder padding
 *   (less code) instead of one kernel per design size (fewer operations when p < MaxOrder; the
 *   same values bit for bit). The default on bare-metal targets; define GPIFTC_SIZED_OBSERVER for
 *   the sized kernels there too.
 * GPIFTC_EIGEN_ALWAYS_INLINE: Eigen's EIGEN_STRONG_INLINE functions (its expression and assignment
 *   kernels) are always inlined, as its own EIGEN_ALWAYS_INLINE ones are: at -Os GCC otherwise calls
 *   out-of-line copies of them even to copy one float, which costs more code and cycles than the
 *   work. The default on bare-metal targets; define GPIFTC_EIGEN_INLINE for Eigen's plain `inline`
 *   there. Effective only when gpiftc's headers are included before Eigen's. */
#ifndef GPIFTC_TARGET_H
#define GPIFTC_TARGET_H

#if !defined(GPIFTC_NO_VSNPRINTF) && !defined(GPIFTC_VSNPRINTF) && \
    !(defined(__unix__) || defined(__APPLE__) || defined(_WIN32))
#define GPIFTC_NO_VSNPRINTF 1
#endif
#if !defined(GPIFTC_COMPACT_TRIG) && !defined(GPIFTC_LIBM_TRIG) && \
    !(defined(__unix__) || defined(__APPLE__) || defined(_WIN32))
#define GPIFTC_COMPACT_TRIG 1
#endif
#if !defined(GPIFTC_PADDED_OBSERVER) && !defined(GPIFTC_SIZED_OBSERVER) && \
    !(defined(__unix__) || defined(__APPLE__) || defined(_WIN32))
#define GPIFTC_PADDED_OBSERVER 1
#endif
#if !defined(GPIFTC_EIGEN_ALWAYS_INLINE) && !defined(GPIFTC_EIGEN_INLINE) && \
    !(defined(__unix__) || defined(__APPLE__) || defined(_WIN32))
#define GPIFTC_EIGEN_ALWAYS_INLINE 1
#endif
#if defined(GPIFTC_EIGEN_ALWAYS_INLINE) && !defined(EIGEN_STRONG_INLINE)
#define EIGEN_STRONG_INLINE inline __attribute__((always_inline))
#endif
#ifndef GPIFTC_STATUS_MESSAGE_SIZE
#define GPIFTC_STATUS_MESSAGE_SIZE 256
#endif

#endif /* GPIFTC_TARGET_H */
