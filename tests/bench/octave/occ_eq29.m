% The Eq. 29 OCC design (paper Table 1 weights) with Octave control: the independent anchor of
% tests/bench/RESULTS.md (Controller design). Run: octave --no-gui -q tests/bench/octave/occ_eq29.m
pkg load control
A = [-7.62 -20.68; 1 0]; B = [1; 0]; C = [-0.063 647.39];
Wp = 1; V = 0.01; R = 1; ybar = 50;
function [Y, U, q] = occ(A, B, C, Wp, V, R, ybar)
  q = 1 / ybar;
  P = care(A', C', B * Wp * B', V);           % filter Riccati
  F = P * C' / V;
  for it = 1:500
    X = care(A, B, C' * q * C, R);            % control Riccati
    G = -(R \ (B' * X));
    n = rows(A);
    Acl = [A, B * G; F * C, A + B * G - F * C];
    N = blkdiag(B * Wp * B', F * V * F');
    Xcl = lyap(Acl, N);
    Y = C * Xcl(1:n, 1:n) * C';
    U = G * Xcl(n+1:end, n+1:end) * G';
    if abs(Y / ybar - 1) < 1e-9, return; end
    q = q * (Y / ybar);
  end
end
t = zeros(1, 7);
for k = 1:7
  tic; [Y, U, q] = occ(A, B, C, Wp, V, R, ybar); t(k) = toc;
end
printf('q = %.6f  Y = %.9f  U = %.6f\n', q, Y, U);
printf('times ms: %s\n', sprintf('%.1f ', 1000 * t));
printf('median ms: %.1f\n', 1000 * median(t(2:end)));
