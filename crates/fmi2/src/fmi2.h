/*
 * servovalve: the project's own declarations of the FMI 2.0 C interface (common,
 * co-simulation and Model Exchange functions), written from the function list of the
 * FMI 2.0 standard.
 *
 * build.rs feeds this file to bindgen, which turns it into $OUT_DIR/fmi2_bindings.rs; the
 * exported functions in src/fmi/exports.rs are checked against the pointer typedefs below
 * at compile time. tests/fmi_header.rs checks every typedef here against the standard's
 * own headers (as shipped with fmpy) with a C compiler.
 *
 * Differences in form from the standard's headers, on purpose:
 *   - the fmi2XxxTYPE names are pointer-to-function typedefs (the standard declares
 *     function types and uses pointers to them), which is what an importer stores and what
 *     bindgen maps to Option<unsafe extern "C" fn ..>;
 *   - no FMI2_Export / function-prefix macros: this header declares no functions.
 */
#ifndef SERVOVALVE_FMI2_H
#define SERVOVALVE_FMI2_H

#include <stddef.h>

/* ---- Platform types ("default" platform) -------------------------------------------- */
typedef void *fmi2Component;            /* an FMU instance */
typedef void *fmi2ComponentEnvironment; /* the importer's pointer, passed back to callbacks */
typedef void *fmi2FMUstate;             /* a saved instance state */
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;

#define fmi2True 1
#define fmi2False 0

/*
 * The enumerations. The guard (and the one around fmi2CallbackFunctions below) lets a
 * translation unit that already holds the standard's declarations include this file to
 * compare the rest with them (tests/fmi_header.rs); what a guard skips is compared there in
 * another translation unit.
 */
#ifndef SERVOVALVE_FMI2_SKIP_ENUMS
typedef enum {
    fmi2OK,
    fmi2Warning,
    fmi2Discard,
    fmi2Error,
    fmi2Fatal,
    fmi2Pending
} fmi2Status;

typedef enum {
    fmi2ModelExchange,
    fmi2CoSimulation
} fmi2Type;

typedef enum {
    fmi2DoStepStatus,
    fmi2PendingStatus,
    fmi2LastSuccessfulTime,
    fmi2Terminated
} fmi2StatusKind;
#endif

/* ---- Callbacks supplied by the importer at instantiation ----------------------------- */
/* logger(environment, instanceName, status, category, format, ...): printf-like. */
typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status,
                                   fmi2String, fmi2String, ...);
typedef void *(*fmi2CallbackAllocateMemory)(size_t, size_t);
typedef void (*fmi2CallbackFreeMemory)(void *);
typedef void (*fmi2StepFinished)(fmi2ComponentEnvironment, fmi2Status);

#ifndef SERVOVALVE_FMI2_SKIP_CALLBACK_STRUCT
typedef struct {
    fmi2CallbackLogger logger;
    fmi2CallbackAllocateMemory allocateMemory;
    fmi2CallbackFreeMemory freeMemory;
    fmi2StepFinished stepFinished;
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

/* What fmi2NewDiscreteStates reports (Model Exchange). */
typedef struct {
    fmi2Boolean newDiscreteStatesNeeded;
    fmi2Boolean terminateSimulation;
    fmi2Boolean nominalsOfContinuousStatesChanged;
    fmi2Boolean valuesOfContinuousStatesChanged;
    fmi2Boolean nextEventTimeDefined;
    fmi2Real nextEventTime;
} fmi2EventInfo;
#endif

/* ---- The functions, as pointer typedefs ---------------------------------------------- */

/* Inquiry, logging, life cycle */
typedef const char *(*fmi2GetTypesPlatformTYPE)(void);
typedef const char *(*fmi2GetVersionTYPE)(void);
typedef fmi2Status (*fmi2SetDebugLoggingTYPE)(fmi2Component, fmi2Boolean loggingOn,
                                              size_t nCategories, const fmi2String categories[]);
typedef fmi2Component (*fmi2InstantiateTYPE)(fmi2String instanceName, fmi2Type fmuType,
                                             fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                             const fmi2CallbackFunctions *functions,
                                             fmi2Boolean visible, fmi2Boolean loggingOn);
typedef void (*fmi2FreeInstanceTYPE)(fmi2Component);
typedef fmi2Status (*fmi2SetupExperimentTYPE)(fmi2Component, fmi2Boolean toleranceDefined,
                                              fmi2Real tolerance, fmi2Real startTime,
                                              fmi2Boolean stopTimeDefined, fmi2Real stopTime);
typedef fmi2Status (*fmi2EnterInitializationModeTYPE)(fmi2Component);
typedef fmi2Status (*fmi2ExitInitializationModeTYPE)(fmi2Component);
typedef fmi2Status (*fmi2TerminateTYPE)(fmi2Component);
typedef fmi2Status (*fmi2ResetTYPE)(fmi2Component);

/* Variable access by value reference */
typedef fmi2Status (*fmi2GetRealTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                      fmi2Real value[]);
typedef fmi2Status (*fmi2GetIntegerTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                         fmi2Integer value[]);
typedef fmi2Status (*fmi2GetBooleanTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                         fmi2Boolean value[]);
typedef fmi2Status (*fmi2GetStringTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                        fmi2String value[]);
typedef fmi2Status (*fmi2SetRealTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                      const fmi2Real value[]);
typedef fmi2Status (*fmi2SetIntegerTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                         const fmi2Integer value[]);
typedef fmi2Status (*fmi2SetBooleanTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                         const fmi2Boolean value[]);
typedef fmi2Status (*fmi2SetStringTYPE)(fmi2Component, const fmi2ValueReference vr[], size_t nvr,
                                        const fmi2String value[]);

/* Saving, restoring and serializing the instance state */
typedef fmi2Status (*fmi2GetFMUstateTYPE)(fmi2Component, fmi2FMUstate *state);
typedef fmi2Status (*fmi2SetFMUstateTYPE)(fmi2Component, fmi2FMUstate state);
typedef fmi2Status (*fmi2FreeFMUstateTYPE)(fmi2Component, fmi2FMUstate *state);
typedef fmi2Status (*fmi2SerializedFMUstateSizeTYPE)(fmi2Component, fmi2FMUstate state,
                                                     size_t *size);
typedef fmi2Status (*fmi2SerializeFMUstateTYPE)(fmi2Component, fmi2FMUstate state,
                                                fmi2Byte serializedState[], size_t size);
typedef fmi2Status (*fmi2DeSerializeFMUstateTYPE)(fmi2Component, const fmi2Byte serializedState[],
                                                  size_t size, fmi2FMUstate *state);

/* Partial derivatives */
typedef fmi2Status (*fmi2GetDirectionalDerivativeTYPE)(fmi2Component,
                                                       const fmi2ValueReference vUnknown_ref[],
                                                       size_t nUnknown,
                                                       const fmi2ValueReference vKnown_ref[],
                                                       size_t nKnown, const fmi2Real dvKnown[],
                                                       fmi2Real dvUnknown[]);

/* Co-simulation */
typedef fmi2Status (*fmi2SetRealInputDerivativesTYPE)(fmi2Component, const fmi2ValueReference vr[],
                                                      size_t nvr, const fmi2Integer order[],
                                                      const fmi2Real value[]);
typedef fmi2Status (*fmi2GetRealOutputDerivativesTYPE)(fmi2Component, const fmi2ValueReference vr[],
                                                       size_t nvr, const fmi2Integer order[],
                                                       fmi2Real value[]);
typedef fmi2Status (*fmi2DoStepTYPE)(fmi2Component, fmi2Real currentCommunicationPoint,
                                     fmi2Real communicationStepSize,
                                     fmi2Boolean noSetFMUStatePriorToCurrentPoint);
typedef fmi2Status (*fmi2CancelStepTYPE)(fmi2Component);
typedef fmi2Status (*fmi2GetStatusTYPE)(fmi2Component, const fmi2StatusKind kind,
                                        fmi2Status *value);
typedef fmi2Status (*fmi2GetRealStatusTYPE)(fmi2Component, const fmi2StatusKind kind,
                                            fmi2Real *value);
typedef fmi2Status (*fmi2GetIntegerStatusTYPE)(fmi2Component, const fmi2StatusKind kind,
                                               fmi2Integer *value);
typedef fmi2Status (*fmi2GetBooleanStatusTYPE)(fmi2Component, const fmi2StatusKind kind,
                                               fmi2Boolean *value);
typedef fmi2Status (*fmi2GetStringStatusTYPE)(fmi2Component, const fmi2StatusKind kind,
                                              fmi2String *value);

/* Model Exchange */
typedef fmi2Status (*fmi2EnterEventModeTYPE)(fmi2Component);
typedef fmi2Status (*fmi2NewDiscreteStatesTYPE)(fmi2Component, fmi2EventInfo *eventInfo);
typedef fmi2Status (*fmi2EnterContinuousTimeModeTYPE)(fmi2Component);
typedef fmi2Status (*fmi2CompletedIntegratorStepTYPE)(fmi2Component,
                                                      fmi2Boolean noSetFMUStatePriorToCurrentPoint,
                                                      fmi2Boolean *enterEventMode,
                                                      fmi2Boolean *terminateSimulation);
typedef fmi2Status (*fmi2SetTimeTYPE)(fmi2Component, fmi2Real time);
typedef fmi2Status (*fmi2SetContinuousStatesTYPE)(fmi2Component, const fmi2Real x[], size_t nx);
typedef fmi2Status (*fmi2GetDerivativesTYPE)(fmi2Component, fmi2Real derivatives[], size_t nx);
typedef fmi2Status (*fmi2GetEventIndicatorsTYPE)(fmi2Component, fmi2Real eventIndicators[],
                                                 size_t ni);
typedef fmi2Status (*fmi2GetContinuousStatesTYPE)(fmi2Component, fmi2Real x[], size_t nx);
typedef fmi2Status (*fmi2GetNominalsOfContinuousStatesTYPE)(fmi2Component, fmi2Real x_nominal[],
                                                            size_t nx);

#endif /* SERVOVALVE_FMI2_H */
