// Linked into test executables of sanitizer builds only. The Vulkan loader unloads the driver and
// layers at vkDestroyInstance; what they still hold then shows up in LeakSanitizer as leaks
// from "<unknown module>", which no suppression can name. Keeping modules loaded lets
// tests/lsan.supp suppress those libraries by name, so only squall's own leaks are reported.
extern "C" int dlclose(void*) { return 0; }
