// Build configuration. The algorithms are templates; their double versions are
// compiled once in src/ (explicit instantiation), and every other translation
// unit sees them as `extern template`, so including a header stays cheap.
#pragma once

#define FLEXDYN_VERSION_MAJOR 0
#define FLEXDYN_VERSION_MINOR 1
#define FLEXDYN_VERSION_PATCH 0
#define FLEXDYN_VERSION "0.1.0"

#ifdef FLEXDYN_INSTANTIATING
#define FLEXDYN_EXTERN_TEMPLATE template
#else
#define FLEXDYN_EXTERN_TEMPLATE extern template
#endif
