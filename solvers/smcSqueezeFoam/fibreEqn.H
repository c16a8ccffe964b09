// Segregation transport, bounded in [0, phiMax] and conservative.
//
// The network follows the plug (mean, gap-averaged) kinematics of the squeeze, not the
// no-slip parabola of the matrix (App. 4.B, docs/model.md section 2):
//     u_plug = epsDot ((x - (x.e_z) e_z)/2 - (z - z0) e_z)
// (r ~ sqrt(h0/h) in the plane, affine through the thickness).  The flowing fraction
// (1 - pSeg) of the local states (Eq. (5.2)) moves with u_plug; the segregated fraction
// pSeg follows only the through-thickness compaction u_c = -epsDot (z - z0) e_z:
//     u_f = (1 - pSeg) u_plug + pSeg u_c = u_plug + pSeg (u_c - u_plug).
// The fibre flux is split accordingly (docs/model.md, section 4):
//   1. plug part  phiPlug, relative to the mesh: zero on the spreading mesh (it moves
//      with u_plug), the radial part epsDot/2 (x_plane . S_f) on the affine mesh (it
//      moves with the z part only).  Its divergence balances the cell volume change,
//      so explicit upwind is a convex combination of old values: 0 <= phi <= phiMax.
//      With platenMotion dynamicMesh (any mould shape) no plug field is known: the
//      fibres ride the mixture flux phi_abs - phi_mesh there.
//   2. slip part  phiSlip = pSeg_f (phi_c - phi_plug,abs): the segregated fibres
//      lag behind.  It is not divergence free (that is the accumulation), so its face
//      flux is receiver limited,
//          F = phiSlip phi_donor (1 - phi_acceptor/phiMax)+,
//      which vanishes as the acceptor cell packs: a packed network is carried
//      by the flow.  Bounded when the slip Courant number is <= 1.
// Both parts are face fluxes (what leaves one cell enters its neighbour), sub-
// cycled so that each Courant number stays <= 0.9: the fibre volume is
// conserved to round-off.
//
// Segregation moves the fibres and nothing else: the network strain of every
// cell follows the same law as without segregation (the friction model of
// createFriction.H), from the local bundle fraction phi/alpha and the strain
// since contact.  With the slip part off (fibres: slip off), or pSeg = 0, the
// fibres stay homogeneous and the run equals the one without segregation.
{
    volScalarField& phiFibre = phiFibrePtr.ref();
    const volScalarField& pSeg = pSegPtr();

    const surfaceScalarField meshPhi(fvc::meshPhi(U));
    const dimensionedScalar rate("epsDot", dimless/dimTime, epsDot);
    const dimensionedScalar z0("fixedLevel", dimLength, fixedLevel);

    // absolute compaction flux of u_c: the affine mesh moves with it exactly
    surfaceScalarField phiC("phiC", meshPhi);
    if (spreading)
    {
        phiC = -rate*((mesh.Cf() & gapDir) - z0)*(mesh.Sf() & gapDir);
    }

    // plug flux relative to the mesh (phiMix: the part the flowing states ride)
    surfaceScalarField phiMix("phiMix", phiAbs - meshPhi);
    if (affineMotion)
    {
        const surfaceVectorField xPlane(mesh.Cf() - (mesh.Cf() & gapDir)*gapDir);
        phiMix = spreading ? 0*meshPhi : 0.5*rate*(xPlane & mesh.Sf());
        // wedge, empty and symmetry planes carry no flux
        forAll(phiMix.boundaryField(), patchi)
        {
            if (polyPatch::constraintType(mesh.boundary()[patchi].type()))
            {
                phiMix.boundaryFieldRef()[patchi] = Zero;
            }
        }
    }
    const surfaceScalarField phiPlugAbs("phiPlugAbs", phiMix + meshPhi);

    surfaceScalarField phiSlip
    (
        "phiSlip",
        (segregationSlip ? 1.0 : 0.0)*fvc::interpolate(pSeg)*(phiC - phiPlugAbs)
    );
    forAll(phiSlip.boundaryField(), patchi)
    {
        if (!phiSlip.boundaryField()[patchi].coupled())
        {
            phiSlip.boundaryFieldRef()[patchi] = Zero;
        }
    }
    const surfaceScalarField minusPhiSlip("minusPhiSlip", -phiSlip);
    // upwind, not a run-time scheme: boundedness of the plug part needs it
    const upwind<scalar> mixUp(mesh, phiMix);
    const upwind<scalar> donor(mesh, phiSlip);
    const upwind<scalar> acceptor(mesh, minusPhiSlip);

    const scalar dt = runTime.deltaTValue();
    const scalarField& Vn = mesh.V().field();
    const scalarField Vo(mesh.moving() ? scalarField(mesh.V0().field()) : scalarField(Vn));

    // Sub-cycles: Courant numbers sum|flux| dt / V <= 0.9 of both parts
    const scalarField sumMix(fvc::surfaceSum(mag(phiMix))().primitiveField());
    const scalarField sumSlip(fvc::surfaceSum(mag(phiSlip))().primitiveField());
    const scalar courant = gMax(dt*max(sumMix, sumSlip)/min(Vn, Vo));
    const label nSub = max(1, label(std::ceil(courant/0.9)));

    // Non-coupled boundaries.  Spreading mesh: its rim is the free front,
    // crossed only by the fountain flow (out mid-gap, back near the platens,
    // zero net); the fibres it carries out re-enter with the inflow, so
    // none leave the charge.  Fixed mesh: the rim is an outlet, fibres leave
    // with the charge, the inflow (air, or none) carries none.
    auto boundaryFlux = [&](surfaceScalarField& F)
    {
        scalar out = 0, in = 0;
        forAll(F.boundaryField(), patchi)
        {
            if (F.boundaryField()[patchi].coupled()) continue;
            const scalarField& q = phiMix.boundaryField()[patchi];
            scalarField& Fp = F.boundaryFieldRef()[patchi];
            forAll(Fp, facei)
            {
                if (q[facei] > 0) { out += Fp[facei]; }
                else { in -= q[facei]; Fp[facei] = 0; }
            }
        }
        if (!spreading) return;
        reduce(out, sumOp<scalar>());
        reduce(in, sumOp<scalar>());
        const scalar cIn = in > VSMALL ? out/in : 0;
        forAll(F.boundaryField(), patchi)
        {
            if (F.boundaryField()[patchi].coupled()) continue;
            const scalarField& q = phiMix.boundaryField()[patchi];
            scalarField& Fp = F.boundaryFieldRef()[patchi];
            forAll(Fp, facei)
            {
                if (q[facei] <= 0) { Fp[facei] = cIn*q[facei]; }
            }
        }
    };

    // Net face flux out of each cell
    auto netOut = [&](const surfaceScalarField& F)
    {
        return scalarField(fvc::surfaceIntegrate(F)().primitiveField()*Vn);
    };

    const dimensionedScalar zero("zero", dimless, Zero);
    const scalar tau = dt/nSub;

    for (label k = 0; k < nSub; ++k)
    {
        const scalarField Vk(Vo + (scalar(k)/nSub)*(Vn - Vo));
        const scalarField Vk1(Vo + (scalar(k + 1)/nSub)*(Vn - Vo));

        // 1. with the plug kinematics
        surfaceScalarField Fphi("Fphi", phiMix*mixUp.interpolate(phiFibre));
        boundaryFlux(Fphi);
        phiFibre.primitiveFieldRef() =
            (phiFibre.primitiveField()*Vk - tau*netOut(Fphi))/Vk1;
        phiFibre.correctBoundaryConditions();

        // 2. slip of the segregated states, receiver limited at the packing limit
        const surfaceScalarField room
        (
            max(1 - acceptor.interpolate(phiFibre)/phiMax, zero)
        );
        const surfaceScalarField Sphi(phiSlip*donor.interpolate(phiFibre)*room);
        phiFibre.primitiveFieldRef() -= tau*netOut(Sphi)/Vk1;
        phiFibre.correctBoundaryConditions();
    }

    Info<< "Fibres: " << nSub << " sub-cycles (Courant " << courant
        << "), total volume = " << gSum(phiFibre.primitiveField()*Vn)
        << " m3, phi in [" << gMin(phiFibre.primitiveField()) << ", "
        << gMax(phiFibre.primitiveField()) << "]" << endl;
}
