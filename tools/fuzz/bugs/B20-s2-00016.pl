:- use_module(library(lists)).
b0(1).
b0(2).
b0(3).
0.25::b1(X0) :- b0(X0).
0.2::b2; 0.3::b3.
1::b4(X0) :- b0(X0).
0.25::c5(2) :- b0(3), b2, \+ b1(3), findall(T1,b4(T1),L2), L2 \= [].
0.5::c5(X2); 0.5::c5(3) :- b4(X1), between(0,3,X2).
d6 :- b4(X1), findall(T2,b4(T2),L3), L3 = [].
f7(X1,a) :- b0(X1), \+ b3, min(max(X1,0),(X1 + X1)) =:= max(X1,2), findall(T2,b4(T2),L3), length(L3,N4).
1/3::f7(X1,b) :- b1(X1), not(b2), f7(X1,b), not(d6), between(0,1,X2), findall(T3,b4(T3),L4), sum_list(L4,S5).
0.15::f7(X4,X5); 0.15::f7(2,X5) :- c5(X1), \+ b2, between(0,2,X2), b3, Y3 is (X2 - 1), between(-1,4,Y3), f7(X4,X5), member(X6,[2]), findall(T7,b1(T7),L8), length(L8,N9), (\+ b1(X4) ; \+ b0(Y3) ; \+ c5(Y3)).
0.5*0.4::f8 :- b1(2), d6, \+ b3, length([],N1), b3, length([],N2).
1-0.3::f8 :- b2, (c5(2) ; b1(2)), f7(X1,X2), sum_list([1,0,2],S3).
0.5*0.4::f8 :- b1(X1), findall(T2,b0(T2),L3), sum_list(L3,S4), (b3 ; b4(2) ; \+ b0(S4)), d6, S4 < S4, b3, length([1,0],N5).
evidence(\+b1(3)).
evidence(b1(1), true).
query(f7(3,a)).
query(d6).
