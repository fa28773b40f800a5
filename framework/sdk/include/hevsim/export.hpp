#pragma once
/// What the SDK library exports. libhevsim_sdk.so is built with hidden visibility
/// (-fvisibility=hidden -fvisibility-inlines-hidden); each public header wraps its declarations in
/// HEVSIM_SDK_API_BEGIN / HEVSIM_SDK_API_END, so what the headers declare is the library's
/// interface and every helper of a source file stays inside it. Inline functions and templates are
/// compiled into each user. docs/architecture.md gives the exported symbol counts.
#if defined(__GNUC__)
#define HEVSIM_SDK_API_BEGIN _Pragma("GCC visibility push(default)")
#define HEVSIM_SDK_API_END _Pragma("GCC visibility pop")
#else
#define HEVSIM_SDK_API_BEGIN
#define HEVSIM_SDK_API_END
#endif
