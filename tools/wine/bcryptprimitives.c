/* A stand-in for Windows' bcryptprimitives.dll, for the win64 check under wine only
 * (tools/win64_check.sh puts it beside fmu-check.exe; it is never packed in an .fmu).
 *
 * Rust's standard library for Windows (1.78 and later) imports ProcessPrng from
 * bcryptprimitives.dll, which every Windows 10 and later has, but Debian 12's wine 8.0
 * does not: without this file neither fmu-check.exe nor the FMUs' DLLs load under that
 * wine. ProcessPrng(data, len) fills data with len random bytes and returns TRUE; here it
 * takes them from wine's RtlGenRandom (advapi32's SystemFunction036). */
#include <windows.h>
#include <ntsecapi.h>

__declspec(dllexport) BOOL WINAPI ProcessPrng(PBYTE data, SIZE_T len)
{
    while (len > 0) {
        ULONG n = len > 0x7fffffff ? 0x7fffffff : (ULONG)len;
        if (!RtlGenRandom(data, n))
            return FALSE;
        data += n;
        len -= n;
    }
    return TRUE;
}
