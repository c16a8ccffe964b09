// Creeping-flow momentum balance of the mixture (no convection, Re << 1):
//   rho dU/dt = -grad(p) + div(mu (grad U + grad U^T))
// The friction stress of the fibre network is a scalar field (Eq. (4.39)); its
// gradient is carried by the mixture stress pPlaten = p + tau# and does not
// appear here (docs/model.md, section 2).
const surfaceScalarField muf("muf", mixture.muf());

fvVectorMatrix UEqn
(
    fvm::ddt(rho, U)
  - fvm::laplacian(muf, U)
  - fvc::div(mixture.mu()*dev2(T(fvc::grad(U))))
);

solve(UEqn == fvc::reconstruct(-fvc::snGrad(p)*mesh.magSf()));
