// Per-step diagnostics of the squeeze, written by the master to
// postProcessing/squeeze/<startTime>/squeeze.dat (read by smcflow.foam.squeeze).
autoPtr<OFstream> diagFilePtr;
if (Pstream::master())
{
    const fileName dir
    (
        runTime.globalPath()/"postProcessing"/"squeeze"/runTime.timeName()
    );
    mkDir(dir);
    diagFilePtr.reset(new OFstream(dir/"squeeze.dat"));
    diagFilePtr()
        << "# time gap epsDot chargeVolume wettedPlatenArea fibreVolume"
        << " meanPSeg maxPSeg segregatedFraction platenMeanM maxTauHash"
        << " minPhiFibre maxPhiFibre residual cuts" << nl;
    diagFilePtr().precision(12);
}
