/* Test-only stand-in for Windows' bcryptprimitives.dll under Debian 12's wine 8.0, which lacks
 * it: Rust's std (>= 1.78) imports ProcessPrng from it for its random hash seeds, so without
 * it the FMU DLLs do not load under that wine. Built by tests/python/test_windows.py and
 * placed beside the host executable (the DLL search order looks there first); never shipped
 * in an FMU: Windows 10 and newer have the real one.
 * ProcessPrng (documented in the Windows SDK) fills `len` bytes and always succeeds; here it is
 * RtlGenRandom (advapi32's SystemFunction036), which takes at most ULONG bytes per call. */
#include <windows.h>

BOOLEAN WINAPI SystemFunction036(PVOID buffer, ULONG length);

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len) {
    while (len > 0) {
        ULONG n = len > 0x40000000u ? 0x40000000u : (ULONG)len;
        if (!SystemFunction036(data, n)) return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}
