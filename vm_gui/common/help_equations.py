"""The model's equations (SPEC section 4) as readable HTML.

Shared by both apps' Help menus.  Plain HTML that QTextBrowser renders:
sub- and superscripts, no MathML.
"""
from __future__ import annotations

_ROWS = [
    ("Tendon (series elastic, SE)",
     "F<sub>SE</sub> = c<sub>T</sub> k<sub>T</sub> ln( exp((L<sub>SE</sub> &minus; L<sub>rT</sub>) / k<sub>T</sub>) + 1 ),"
     "&nbsp; L<sub>SE</sub> = (L<sub>MT</sub> &minus; L<sub>0</sub> L) / L<sub>0T</sub>"),
    ("Parallel elastic PE1 (once per muscle)",
     "F<sub>PE1</sub> = c<sub>1</sub> k<sub>1</sub> ln( exp((L/L<sub>max</sub> &minus; L<sub>r1</sub>) / k<sub>1</sub>) + 1 ) + &eta; V"),
    ("Thick-filament compression PE2",
     "F<sub>PE2</sub> = min(0, c<sub>2</sub> (exp(k<sub>2</sub> (L &minus; L<sub>r2</sub>)) &minus; 1))"),
    ("Force-length FL",
     "FL(L) = exp( &minus;| (L<sup>&beta;</sup> &minus; 1) / &omega; |<sup>&rho;</sup> )"
     "&nbsp; (&omega;, &beta;, &rho; = FL_omega, FL_beta, FL_rho)"),
    ("Force-velocity FV, shortening (V &le; 0)",
     "FV = (V<sub>max</sub> &minus; V) / (V<sub>max</sub> + (cV<sub>0</sub> + cV<sub>1</sub> L) V)"),
    ("Force-velocity FV, lengthening (V &gt; 0)",
     "FV = (b<sub>V</sub> &minus; (aV<sub>0</sub> + aV<sub>1</sub> L + aV<sub>2</sub> L<sup>2</sup>) V) / (b<sub>V</sub> + V)"),
    ("V<sub>0.5</sub> (derived)",
     "V<sub>0.5</sub> = V<sub>max</sub> / (cV<sub>0</sub> + cV<sub>1</sub> + 2): FV(V<sub>0.5</sub>) = 0.5 at L = 1"),
    ("Activation-frequency Af",
     "Af = 1 &minus; exp( &minus;( Y S f<sub>eff</sub> / (a<sub>f</sub> n<sub>f</sub>) )<sup>n<sub>f</sub></sup> ),"
     "&nbsp; n<sub>f</sub> = n<sub>f0</sub> + n<sub>f1</sub> (1/L<sub>x</sub> &minus; 1);"
     " L<sub>x</sub> = L<sub>eff</sub> (Brown &amp; Cheng) or L (other strategies); f<sub>eff</sub> in units of f<sub>0.5</sub>"),
    ("Rise and fall",
     "f&#775;<sub>int</sub> = (f<sub>env</sub> &minus; f<sub>int</sub>) / T<sub>f</sub>,&nbsp; "
     "f&#775;<sub>eff</sub> = (f<sub>int</sub> &minus; f<sub>eff</sub>) / T<sub>f</sub>;<br>"
     "T<sub>f</sub> = T<sub>f1</sub> L<sup>2</sup> + T<sub>f2</sub> f<sub>env</sub> while f<sub>int</sub> &ge; f<sub>eff</sub>,"
     " else (T<sub>f3</sub> + T<sub>f4</sub> Af) / L"),
    ("Sag (per unit)",
     "S&#775; = (a<sub>S</sub> &minus; S) / T<sub>S</sub>,&nbsp; a<sub>S</sub> = a<sub>S2</sub> when f<sub>eff</sub> &ge; 0.1,"
     " else a<sub>S1</sub>; no sag when a<sub>S1</sub> = a<sub>S2</sub>"),
    ("Yield",
     "Y&#775; = (1 &minus; c<sub>Y</sub> (1 &minus; exp(&minus;|V| / V<sub>Y</sub>)) &minus; Y) / T<sub>Y</sub>;"
     " no yield when c<sub>Y</sub> = 0"),
    ("Effective length (Brown &amp; Cheng only)",
     "L&#775;<sub>eff</sub> = (L &minus; L<sub>eff</sub>)<sup>3</sup> / (T<sub>L</sub> (1 &minus; Af))"),
    ("Contractile element, discrete recruitment",
     "F<sub>CE</sub> = F<sub>PE1</sub> + &Sigma;<sub>i</sub> (F<sub>PE2</sub> + FL<sub>i</sub> FV<sub>i</sub>)"
     " &Sigma;<sub>j&isin;i</sub> Af<sub>j</sub> PCSA<sub>j</sub> &nbsp;(&ge; 0)"),
    ("Contractile element, continuous recruitment",
     "F<sub>CE</sub> = F<sub>PE1</sub> + U<sub>eff</sub> &Sigma;<sub>i</sub> W<sub>i</sub> Af<sub>i</sub>"
     " (F<sub>PE2</sub> + FL<sub>i</sub> FV<sub>i</sub>)"),
    ("Contractile element, intramuscular FES",
     "F<sub>CE</sub> = &Sigma;<sub>i</sub> f<sub>eff,i</sub> P<sub>i</sub> Af<sub>i</sub> FL<sub>i</sub> FV<sub>i</sub>"
     " + max(0, F<sub>PE1</sub> + &Sigma;<sub>i</sub> P<sub>i</sub> Af<sub>i</sub> F<sub>PE2</sub>)"),
    ("Muscle mass",
     "(Mass / 2000 kg) a = F<sub>0</sub> (F<sub>SE</sub> &minus; F<sub>CE</sub>);"
     " V&#775; = a / (L<sub>0</sub>/100 m), L&#775; = V"),
]

_NOTES = """
<p>Notation: L is the fascicle length in L<sub>0</sub>, V its velocity in L<sub>0</sub>/s
(negative = shortening); forces are in units of F<sub>0</sub>. Time constants
(T<sub>L</sub>, T<sub>f1</sub>..T<sub>f4</sub>, T<sub>S</sub>, T<sub>Y</sub>) are stored in milliseconds
and used in seconds.</p>
<p>The manual's table prints T<sub>f1</sub> L and some rounded coefficients; the
shipped databases and the equations above (those of the original's generated
models) are the ones used.</p>
<p>References: Brown, Cheng &amp; Loeb (1999); Brown &amp; Loeb (2000); Cheng, Brown &amp; Loeb (2000).</p>
"""


def equations_html() -> str:
    """The model's equations as an HTML document."""
    rows = "\n".join(
        f"<tr><td style='padding:4px 10px 4px 0; vertical-align:top'><b>{name}</b></td>"
        f"<td style='padding:4px 0'>{eq}</td></tr>" for name, eq in _ROWS)
    return ("<html><body><h2>Virtual Muscle model equations</h2>"
            f"<table>{rows}</table>{_NOTES}</body></html>")
