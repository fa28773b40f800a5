#pragma once
// What the kernel library exports: libhevsim_kernel.so is built with hidden visibility
// (-fvisibility=hidden -fvisibility-inlines-hidden); each kernel header wraps its declarations in
// HEVSIM_KERNEL_API_BEGIN / HEVSIM_KERNEL_API_END, so the headers are the kernel's interface (for
// the CLI, the batch libraries, the tests and the Python module) and the helpers of its source
// files stay inside. docs/architecture.md gives the exported symbol counts.
#if defined(__GNUC__)
#define HEVSIM_KERNEL_API_BEGIN _Pragma("GCC visibility push(default)")
#define HEVSIM_KERNEL_API_END _Pragma("GCC visibility pop")
#else
#define HEVSIM_KERNEL_API_BEGIN
#define HEVSIM_KERNEL_API_END
#endif
