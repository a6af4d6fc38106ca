#pragma once
// What libfilmcomp exports. The library is built with hidden symbols, so a shared libfilmcomp.so
// exports exactly the classes and functions these headers mark FILMCOMP_API, and the nodes and
// kernels inside can change without breaking the programs linked to it.
#define FILMCOMP_API __attribute__((visibility("default")))
