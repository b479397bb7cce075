// A source including the backend interface: a backend may, a technique may not.
#include <squall/rhi/driver.h>
