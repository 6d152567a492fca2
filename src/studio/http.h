// cpp-httplib, included the way Debian's libcpp-httplib was built: the class layouts depend on
// these switches, so every file that includes httplib.h must see the same ones as the library
// (see /usr/lib/x86_64-linux-gnu/pkgconfig/cpp-httplib.pc). Link with -lcpp-httplib.
#pragma once

#ifndef CPPHTTPLIB_OPENSSL_SUPPORT
#define CPPHTTPLIB_OPENSSL_SUPPORT 1
#endif
#ifndef CPPHTTPLIB_ZLIB_SUPPORT
#define CPPHTTPLIB_ZLIB_SUPPORT 1
#endif
#ifndef CPPHTTPLIB_BROTLI_SUPPORT
#define CPPHTTPLIB_BROTLI_SUPPORT 1
#endif
#include <httplib.h>
