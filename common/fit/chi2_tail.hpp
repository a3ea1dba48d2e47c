// Upper tail of the chi-square distribution, for the p-value of a fit's chi2.
#pragma once

namespace sj::fit {

// P(X >= chi2) for X ~ chi-square with dof degrees of freedom: the regularised upper incomplete
// gamma Q(dof/2, chi2/2). NaN for dof <= 0 or a non-finite / negative chi2.
double chi2_upper_tail(double chi2, int dof);

}  // namespace sj::fit
