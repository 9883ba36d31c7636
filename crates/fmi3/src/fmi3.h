/*
 * servovalve: the project's own declarations of the FMI 3.0 C interface that a
 * Co-Simulation FMU exports (the common functions and the Co-Simulation functions),
 * written from the function list of the FMI 3.0 standard (sections 2.2, 2.3 and 4).
 *
 * build.rs feeds this file to bindgen, which turns it into $OUT_DIR/fmi3_bindings.rs; the
 * exported functions written by fmi3::export_fmi3! are checked against the pointer
 * typedefs below at compile time. tests/fmi3_header.rs checks every typedef here against
 * the standard's own headers (as shipped with fmpy) with a C compiler.
 *
 * FMI 3.0 has no interface-type enumeration (fmi2Type): each interface type has its own
 * instantiation function.
 *
 * Differences in form from the standard's headers, on purpose:
 *   - the fmi3XxxTYPE names are pointer-to-function typedefs (the standard declares
 *     function types), which is what an importer stores and what bindgen maps to
 *     Option<unsafe extern "C" fn ..>;
 *   - no export or function-prefix macros: this header declares no functions.
 *
 * The Model Exchange and Scheduled Execution functions are declared too: the FMU declares
 * neither interface type, but exports them (returning fmi3Error), as importers such as
 * fmpy load every function of the standard.
 */
#ifndef SERVOVALVE_FMI3_H
#define SERVOVALVE_FMI3_H

/* No <stdbool.h>: the Windows cross build's bindgen finds mingw-w64's headers, which lack
 * it; fmi3Boolean is _Bool, which is what the standard's "bool" means. The standard's
 * fmi3True/fmi3False macros are not needed by the Rust side and not repeated here. */
#include <stddef.h>
#include <stdint.h>

/* ---- Platform types ------------------------------------------------------------------ */
typedef void *fmi3Instance;            /* an FMU instance */
typedef void *fmi3InstanceEnvironment; /* the importer's pointer, passed back to callbacks */
typedef void *fmi3FMUState;            /* a saved instance state */
typedef uint32_t fmi3ValueReference;
typedef float fmi3Float32;
typedef double fmi3Float64;
typedef int8_t fmi3Int8;
typedef uint8_t fmi3UInt8;
typedef int16_t fmi3Int16;
typedef uint16_t fmi3UInt16;
typedef int32_t fmi3Int32;
typedef uint32_t fmi3UInt32;
typedef int64_t fmi3Int64;
typedef uint64_t fmi3UInt64;
typedef _Bool fmi3Boolean;
typedef char fmi3Char;
typedef const fmi3Char *fmi3String;
typedef uint8_t fmi3Byte;
typedef const fmi3Byte *fmi3Binary;
typedef _Bool fmi3Clock;

/*
 * The enumerations. The guard lets a translation unit that already holds the standard's
 * declarations include this file to compare the rest with them (tests/fmi3_header.rs).
 */
#ifndef SERVOVALVE_FMI3_SKIP_ENUMS
typedef enum {
    fmi3OK,
    fmi3Warning,
    fmi3Discard,
    fmi3Error,
    fmi3Fatal
} fmi3Status;

typedef enum {
    fmi3Independent,
    fmi3Constant,
    fmi3Fixed,
    fmi3Tunable,
    fmi3Discrete,
    fmi3Dependent
} fmi3DependencyKind;

typedef enum {
    fmi3IntervalNotYetKnown,
    fmi3IntervalUnchanged,
    fmi3IntervalChanged
} fmi3IntervalQualifier;
#endif

/* ---- Callbacks supplied by the importer at instantiation ----------------------------- */
/* logMessage(environment, status, category, message): the message is plain text. */
typedef void (*fmi3LogMessageCallback)(fmi3InstanceEnvironment instanceEnvironment,
                                       fmi3Status status, fmi3String category,
                                       fmi3String message);
typedef void (*fmi3ClockUpdateCallback)(fmi3InstanceEnvironment instanceEnvironment);
typedef void (*fmi3IntermediateUpdateCallback)(
    fmi3InstanceEnvironment instanceEnvironment, fmi3Float64 intermediateUpdateTime,
    fmi3Boolean intermediateVariableSetRequested, fmi3Boolean intermediateVariableGetAllowed,
    fmi3Boolean intermediateStepFinished, fmi3Boolean canReturnEarly,
    fmi3Boolean *earlyReturnRequested, fmi3Float64 *earlyReturnTime);
/* The standard declares the two preemption callbacks without a prototype, "()". */
typedef void (*fmi3LockPreemptionCallback)();
typedef void (*fmi3UnlockPreemptionCallback)();

/* ---- The common functions, as pointer typedefs --------------------------------------- */

/* Inquiry and logging */
typedef const char *(*fmi3GetVersionTYPE)(void);
typedef fmi3Status (*fmi3SetDebugLoggingTYPE)(fmi3Instance, fmi3Boolean loggingOn,
                                              size_t nCategories, const fmi3String categories[]);

/* Creation and destruction of instances */
typedef fmi3Instance (*fmi3InstantiateModelExchangeTYPE)(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage);
typedef fmi3Instance (*fmi3InstantiateCoSimulationTYPE)(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate);
typedef fmi3Instance (*fmi3InstantiateScheduledExecutionTYPE)(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption);
typedef void (*fmi3FreeInstanceTYPE)(fmi3Instance);

/* Initialization, events, termination, reset */
typedef fmi3Status (*fmi3EnterInitializationModeTYPE)(fmi3Instance, fmi3Boolean toleranceDefined,
                                                      fmi3Float64 tolerance,
                                                      fmi3Float64 startTime,
                                                      fmi3Boolean stopTimeDefined,
                                                      fmi3Float64 stopTime);
typedef fmi3Status (*fmi3ExitInitializationModeTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3EnterEventModeTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3TerminateTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3ResetTYPE)(fmi3Instance);

/* Variable access by value reference: (instance, vr[], nvr, values[], nValues) */
#define SERVOVALVE_FMI3_GET(T)                                                                 \
    typedef fmi3Status (*fmi3Get##T##TYPE)(fmi3Instance, const fmi3ValueReference vr[],      \
                                           size_t nvr, fmi3##T values[], size_t nValues);
#define SERVOVALVE_FMI3_SET(T)                                                                 \
    typedef fmi3Status (*fmi3Set##T##TYPE)(fmi3Instance, const fmi3ValueReference vr[],      \
                                           size_t nvr, const fmi3##T values[],               \
                                           size_t nValues);
SERVOVALVE_FMI3_GET(Float32)
SERVOVALVE_FMI3_GET(Float64)
SERVOVALVE_FMI3_GET(Int8)
SERVOVALVE_FMI3_GET(UInt8)
SERVOVALVE_FMI3_GET(Int16)
SERVOVALVE_FMI3_GET(UInt16)
SERVOVALVE_FMI3_GET(Int32)
SERVOVALVE_FMI3_GET(UInt32)
SERVOVALVE_FMI3_GET(Int64)
SERVOVALVE_FMI3_GET(UInt64)
SERVOVALVE_FMI3_GET(Boolean)
SERVOVALVE_FMI3_GET(String)
SERVOVALVE_FMI3_SET(Float32)
SERVOVALVE_FMI3_SET(Float64)
SERVOVALVE_FMI3_SET(Int8)
SERVOVALVE_FMI3_SET(UInt8)
SERVOVALVE_FMI3_SET(Int16)
SERVOVALVE_FMI3_SET(UInt16)
SERVOVALVE_FMI3_SET(Int32)
SERVOVALVE_FMI3_SET(UInt32)
SERVOVALVE_FMI3_SET(Int64)
SERVOVALVE_FMI3_SET(UInt64)
SERVOVALVE_FMI3_SET(Boolean)
SERVOVALVE_FMI3_SET(String)
#undef SERVOVALVE_FMI3_GET
#undef SERVOVALVE_FMI3_SET
typedef fmi3Status (*fmi3GetBinaryTYPE)(fmi3Instance, const fmi3ValueReference vr[], size_t nvr,
                                        size_t valueSizes[], fmi3Binary values[],
                                        size_t nValues);
typedef fmi3Status (*fmi3SetBinaryTYPE)(fmi3Instance, const fmi3ValueReference vr[], size_t nvr,
                                        const size_t valueSizes[], const fmi3Binary values[],
                                        size_t nValues);
typedef fmi3Status (*fmi3GetClockTYPE)(fmi3Instance, const fmi3ValueReference vr[], size_t nvr,
                                       fmi3Clock values[]);
typedef fmi3Status (*fmi3SetClockTYPE)(fmi3Instance, const fmi3ValueReference vr[], size_t nvr,
                                       const fmi3Clock values[]);

/* Variable dependencies */
typedef fmi3Status (*fmi3GetNumberOfVariableDependenciesTYPE)(fmi3Instance,
                                                              fmi3ValueReference valueReference,
                                                              size_t *nDependencies);
typedef fmi3Status (*fmi3GetVariableDependenciesTYPE)(
    fmi3Instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[],
    fmi3ValueReference independents[], size_t elementIndicesOfIndependents[],
    fmi3DependencyKind dependencyKinds[], size_t nDependencies);

/* Saving, restoring and serializing the instance state */
typedef fmi3Status (*fmi3GetFMUStateTYPE)(fmi3Instance, fmi3FMUState *FMUState);
typedef fmi3Status (*fmi3SetFMUStateTYPE)(fmi3Instance, fmi3FMUState FMUState);
typedef fmi3Status (*fmi3FreeFMUStateTYPE)(fmi3Instance, fmi3FMUState *FMUState);
typedef fmi3Status (*fmi3SerializedFMUStateSizeTYPE)(fmi3Instance, fmi3FMUState FMUState,
                                                     size_t *size);
typedef fmi3Status (*fmi3SerializeFMUStateTYPE)(fmi3Instance, fmi3FMUState FMUState,
                                                fmi3Byte serializedState[], size_t size);
typedef fmi3Status (*fmi3DeserializeFMUStateTYPE)(fmi3Instance, const fmi3Byte serializedState[],
                                                  size_t size, fmi3FMUState *FMUState);

/* Partial derivatives */
typedef fmi3Status (*fmi3GetDirectionalDerivativeTYPE)(
    fmi3Instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);
typedef fmi3Status (*fmi3GetAdjointDerivativeTYPE)(
    fmi3Instance, const fmi3ValueReference unknowns[], size_t nUnknowns,
    const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed,
    fmi3Float64 sensitivity[], size_t nSensitivity);

/* Configuration mode */
typedef fmi3Status (*fmi3EnterConfigurationModeTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3ExitConfigurationModeTYPE)(fmi3Instance);

/* Clocks */
typedef fmi3Status (*fmi3GetIntervalDecimalTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                                 size_t nvr, fmi3Float64 intervals[],
                                                 fmi3IntervalQualifier qualifiers[]);
typedef fmi3Status (*fmi3GetIntervalFractionTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                                  size_t nvr, fmi3UInt64 counters[],
                                                  fmi3UInt64 resolutions[],
                                                  fmi3IntervalQualifier qualifiers[]);
typedef fmi3Status (*fmi3GetShiftDecimalTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                              size_t nvr, fmi3Float64 shifts[]);
typedef fmi3Status (*fmi3GetShiftFractionTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                               size_t nvr, fmi3UInt64 counters[],
                                               fmi3UInt64 resolutions[]);
typedef fmi3Status (*fmi3SetIntervalDecimalTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                                 size_t nvr, const fmi3Float64 intervals[]);
typedef fmi3Status (*fmi3SetIntervalFractionTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                                  size_t nvr, const fmi3UInt64 counters[],
                                                  const fmi3UInt64 resolutions[]);
typedef fmi3Status (*fmi3SetShiftDecimalTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                              size_t nvr, const fmi3Float64 shifts[]);
typedef fmi3Status (*fmi3SetShiftFractionTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                               size_t nvr, const fmi3UInt64 counters[],
                                               const fmi3UInt64 resolutions[]);
typedef fmi3Status (*fmi3EvaluateDiscreteStatesTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3UpdateDiscreteStatesTYPE)(
    fmi3Instance, fmi3Boolean *discreteStatesNeedUpdate, fmi3Boolean *terminateSimulation,
    fmi3Boolean *nominalsOfContinuousStatesChanged, fmi3Boolean *valuesOfContinuousStatesChanged,
    fmi3Boolean *nextEventTimeDefined, fmi3Float64 *nextEventTime);

/* ---- Co-Simulation ------------------------------------------------------------------- */
typedef fmi3Status (*fmi3EnterStepModeTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3GetOutputDerivativesTYPE)(fmi3Instance, const fmi3ValueReference vr[],
                                                   size_t nvr, const fmi3Int32 orders[],
                                                   fmi3Float64 values[], size_t nValues);
typedef fmi3Status (*fmi3DoStepTYPE)(fmi3Instance, fmi3Float64 currentCommunicationPoint,
                                     fmi3Float64 communicationStepSize,
                                     fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                     fmi3Boolean *eventHandlingNeeded,
                                     fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                     fmi3Float64 *lastSuccessfulTime);

/* ---- Model Exchange (exported, refused: this FMU is Co-Simulation only) -------------- */
typedef fmi3Status (*fmi3EnterContinuousTimeModeTYPE)(fmi3Instance);
typedef fmi3Status (*fmi3CompletedIntegratorStepTYPE)(fmi3Instance,
                                                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                      fmi3Boolean *enterEventMode,
                                                      fmi3Boolean *terminateSimulation);
typedef fmi3Status (*fmi3SetTimeTYPE)(fmi3Instance, fmi3Float64 time);
typedef fmi3Status (*fmi3SetContinuousStatesTYPE)(fmi3Instance,
                                                  const fmi3Float64 continuousStates[],
                                                  size_t nContinuousStates);
typedef fmi3Status (*fmi3GetContinuousStateDerivativesTYPE)(fmi3Instance,
                                                            fmi3Float64 derivatives[],
                                                            size_t nContinuousStates);
typedef fmi3Status (*fmi3GetEventIndicatorsTYPE)(fmi3Instance, fmi3Float64 eventIndicators[],
                                                 size_t nEventIndicators);
typedef fmi3Status (*fmi3GetContinuousStatesTYPE)(fmi3Instance, fmi3Float64 continuousStates[],
                                                  size_t nContinuousStates);
typedef fmi3Status (*fmi3GetNominalsOfContinuousStatesTYPE)(fmi3Instance, fmi3Float64 nominals[],
                                                            size_t nContinuousStates);
typedef fmi3Status (*fmi3GetNumberOfEventIndicatorsTYPE)(fmi3Instance, size_t *nEventIndicators);
typedef fmi3Status (*fmi3GetNumberOfContinuousStatesTYPE)(fmi3Instance,
                                                          size_t *nContinuousStates);

/* ---- Scheduled Execution (exported, refused) ----------------------------------------- */
typedef fmi3Status (*fmi3ActivateModelPartitionTYPE)(fmi3Instance,
                                                     fmi3ValueReference clockReference,
                                                     fmi3Float64 activationTime);

#endif /* SERVOVALVE_FMI3_H */
