// jemalloc_conf.cpp: the allocator settings of csgc's executables.
//
// Linked only into executables (the driver and the benchmarks), and only when
// they are linked with jemalloc (CSGC_ALLOCATOR=jemalloc, the default outside
// sanitizer builds). jemalloc reads this symbol at its first allocation.
//
// A large scene's front end makes millions of small allocations (AST nodes,
// checked solids, IR arrays) into fresh memory: with 4 KiB pages, first-touch
// page faults were a third of its time. Transparent huge pages for jemalloc's
// arenas and metadata take most of them away (10^5 spheres: 1.7 s -> 0.9 s
// from source text to a ready interpreter); where the system disables THP the
// setting does nothing.
extern "C" {
const char *malloc_conf = "thp:always,metadata_thp:always";
}
